"""What the report reads from a results DataFrame (:func:`freeflyer.load_results`): one run's
samples selected by its identity keys, per-run measures, the Monte-Carlo table, the extra JSON
files of the results root. No plotting here.

Runs are selected by their config values (``{"scenario.name": "pm_capture", "uncertainty.level": 0.1}``:
the parameter columns ``scenario_name``, ``uncertainty_level`` ... of the run records), never by
where their files are. A report indexes its frame once (:func:`index_runs`): the figures and
claims select runs of it hundreds of times, and the index gives the same frames without comparing
every row again each time.
"""
from __future__ import annotations

import json
import weakref
from functools import lru_cache
from pathlib import Path

import numpy as np
import pandas as pd

__all__ = ["NotInDataset", "PM_NOMINAL", "PM_PAPER_RUN", "PM_T_F", "EXTRA_FILES", "index_runs", "select_run",
           "runs_matching",
           "describe", "robot_for", "configurations", "capture_start", "thrust_magnitude", "joint_columns",
           "run_measures", "monte_carlo_runs", "monte_carlo_table", "load_extras"]

# P&M §IV.2: the planner's nominal settings (a2 = 0.2 a1, symmetric grasp) ...
PM_NOMINAL = {"planner.decel_ratio": 0.2, "planner.grasp_misalignment_deg": 0.0}
# ... and the runs of Figs. 4-7: controller model perturbed by up to 10 %, our seed 0.
PM_PAPER_RUN = {"scenario.name": "pm_capture", "uncertainty.level": 0.1, "uncertainty.seed": 0, **PM_NOMINAL}
PM_T_F = 15.0  # s, P&M §IV.2 final time of the chase (the grasp)
MC_CONTROLLERS = ("mb1", "mb2", "tj")
EXTRA_FILES = {"table1": "table1.json", "jstar_convergence": "jstar_convergence.json",
               "selfcheck": "selfcheck.json"}


class NotInDataset(LookupError):
    """What a figure or claim needs is not in the dataset; the message says what."""


def describe(keys: dict) -> str:
    return ", ".join(f"{k}={v}" for k, v in keys.items())


def column(key: str) -> str:
    """Column of a config key: ``uncertainty.level`` -> ``uncertainty_level`` (SQL-friendly names)."""
    return key.replace(".", "_")


def _mask(df: pd.DataFrame, keys: dict, cache: dict | None = None) -> np.ndarray:
    """(n,) bool: the rows of ``df`` whose columns equal ``keys``. ``cache`` (a dict kept with
    the frame, :class:`_RunIndex`) keeps each column's comparison / numeric conversion, which are
    the same for every selection of the same frame."""
    mask = np.ones(len(df), bool)
    for key, value in keys.items():
        key = key if key in df.columns else column(key)
        if key not in df.columns:
            return np.zeros(len(df), bool)
        if isinstance(value, bool) or isinstance(value, str):
            ident = ("eq", key, type(value), value)
            eq = None if cache is None else cache.get(ident)
            if eq is None:
                eq = (df[key] == value).fillna(False).to_numpy(bool)
                if cache is not None:
                    cache[ident] = eq
            mask &= eq
        elif isinstance(value, (int, float, np.number)):
            vals = None if cache is None else cache.get(("num", key))
            if vals is None:
                vals = pd.to_numeric(df[key], errors="coerce").astype(float).to_numpy()
                if cache is not None:
                    cache[("num", key)] = vals
            mask &= np.isclose(vals, float(value), rtol=0.0, atol=1e-12)   # NaN never matches
        else:
            raise TypeError(f"selection key {key}: unsupported value {value!r}")
    return mask


class _RunIndex:
    """The runs of one results frame, found once: each run's row positions (frame order), which
    rows have a sample time, the status column, and the per-column comparisons of :func:`_mask`.

    Selections through it return exactly what the frame-wide ones do (same rows, order, dtypes,
    attrs); they only avoid comparing every row of the frame again for every selection."""

    def __init__(self, df: pd.DataFrame):
        self.frame = weakref.ref(df)   # not a reference: the index goes with the frame
        codes, uniques = pd.factorize(df["run"], sort=False)
        self.codes = codes
        self.names = [str(u) for u in uniques]
        order = np.argsort(codes, kind="stable")
        bounds = np.cumsum(np.bincount(codes, minlength=len(self.names)))[:-1]
        self.positions = dict(zip(self.names, np.split(order, bounds)))   # ascending (frame order)
        self.has_t = df["t"].notna().to_numpy(bool)
        self.status = df["status"].to_numpy()
        self.cache: dict = {}   # _mask's column comparisons; memo of whole-frame results

    def matching(self, keys: dict) -> list[str]:
        mask = _mask(self.frame(), keys, self.cache)
        return sorted(self.names[c] for c in np.unique(self.codes[mask]))


_INDEXES: dict[int, _RunIndex] = {}


def index_runs(df: pd.DataFrame) -> pd.DataFrame:
    """Index the runs of ``df`` for the rest of its life and return it: :func:`select_run`,
    :func:`runs_matching` and :func:`monte_carlo_runs` of this very frame then find their rows
    through an index built once (a report selects runs of the same frame hundreds of times) and
    return the same frames as without it. ``df`` must not be changed afterwards. A frame
    without the columns ``run``, ``t``, ``status`` (or with a run without a name) is returned
    unindexed."""
    usable = (not df.empty and {"run", "t", "status"} <= set(df.columns) and df["run"].notna().all())
    if usable and _index_of(df) is None:
        key = id(df)
        _INDEXES[key] = _RunIndex(df)
        weakref.finalize(df, _INDEXES.pop, key, None)
    return df


def _index_of(df) -> _RunIndex | None:
    idx = _INDEXES.get(id(df))
    return idx if idx is not None and idx.frame() is df else None


def runs_matching(df: pd.DataFrame, keys: dict) -> list[str]:
    """Ids (``run`` column) of the runs whose config values equal ``keys``, sorted."""
    if df.empty:
        return []
    idx = _index_of(df)
    if idx is not None:
        return idx.matching(keys)
    return sorted(df.loc[_mask(df, keys), "run"].unique())


def select_run(df: pd.DataFrame, keys: dict, what: str = "") -> pd.DataFrame:
    """Samples of the one run matching ``keys``, sorted by t, with ``attrs`` run/status/message.

    Several matching runs (the same settings in two directories): a run with status ok is
    preferred, then the first by name. Raises :class:`NotInDataset` when no run matches or
    the matching runs have no samples (e.g. failed at start; the message says so).
    """
    names = runs_matching(df, keys)
    label = f"{what}: " if what else ""
    if not names:
        raise NotInDataset(f"{label}no run with {describe(keys)}")
    idx = _index_of(df)
    if idx is not None:
        return _select_indexed(idx, names, label)
    sub = df[df["run"].isin(names)]
    with_samples = [n for n in names if sub.loc[sub["run"] == n, "t"].notna().any()]
    if not with_samples:
        first = sub.iloc[0]
        raise NotInDataset(f"{label}run {first['run']} ({first['status']}: {first['message']}) has no samples")
    ok = [n for n in with_samples if sub.loc[sub["run"] == n, "status"].iloc[0] == "ok"]
    name = (ok or with_samples)[0]
    run = sub[(sub["run"] == name) & sub["t"].notna()].sort_values("t", kind="stable").reset_index(drop=True)
    run.attrs.update(run=name, status=str(run["status"].iloc[0]), message=str(run["message"].iloc[0] or ""))
    return run


def _rows(df: pd.DataFrame, pos: np.ndarray) -> pd.DataFrame:
    """``df.take(pos)`` for ascending positions ``pos``; a slice when they are consecutive (a
    run's rows are, as :func:`freeflyer.load_results` writes them), which costs no copy."""
    if len(pos) and pos[-1] - pos[0] + 1 == len(pos):
        return df.iloc[int(pos[0]):int(pos[-1]) + 1]
    return df.take(pos)


def _select_indexed(idx: _RunIndex, names: list[str], label: str) -> pd.DataFrame:
    """:func:`select_run` through the index: the same choice among ``names``, the same frame."""
    df = idx.frame()
    with_samples = [n for n in names if idx.has_t[idx.positions[n]].any()]
    if not with_samples:
        first = df.iloc[int(min(idx.positions[n][0] for n in names))]
        raise NotInDataset(f"{label}run {first['run']} ({first['status']}: {first['message']}) has no samples")
    ok = [n for n in with_samples if idx.status[idx.positions[n][0]] == "ok"]
    name = (ok or with_samples)[0]
    run = idx.cache.get(("run", name))
    if run is None:   # taking the rows out of the frame is most of a selection: once per run
        pos = idx.positions[name]
        run = _rows(df, pos[idx.has_t[pos]])
        if not run["t"].is_monotonic_increasing:   # a stable sort of sorted times changes nothing
            run = run.sort_values("t", kind="stable")
        run = run.reset_index(drop=True)
        run.attrs.update(run=name, status=str(run["status"].iloc[0]), message=str(run["message"].iloc[0] or ""))
        idx.cache[("run", name)] = run
    return run.copy()   # the caller's own frame, as without the index


@lru_cache(maxsize=None)
def _load_robot(name: str):
    from freeflyer.model.robot import load_robot

    return load_robot(name)


def robot_for(run: pd.DataFrame):
    """The built-in robot a run used (``robot.name``).

    The papers' figures are drawn for the papers' robots; a run of a robot of the user's own
    (a ``robot=<file>``, not a built-in name) is :class:`NotInDataset` for them, so the report
    of a folder of one's own robots leaves those figures out instead of failing (its own sweep
    figures read the samples' columns, not the robot)."""
    from freeflyer.model.robot import builtin_robot_names

    name = str(run["robot_name"].iloc[0])
    if name not in builtin_robot_names():
        raise NotInDataset(f"run {run.attrs.get('run', run['run'].iloc[0])}: robot {name!r} is not one of the "
                           f"papers' robots ({', '.join(builtin_robot_names())})")
    return _load_robot(name)


def configurations(run: pd.DataFrame, robot) -> np.ndarray:
    """(n, nq) generalized coordinates q of every sample, ``coordinate_names`` order."""
    cols = [f"q_{n}" for n in robot.coordinate_names]
    missing = [c for c in cols if c not in run.columns]
    if missing:
        raise NotInDataset(f"run {run.attrs.get('run')}: no columns {', '.join(missing)}")
    return run[cols].to_numpy(float)


def capture_start(run: pd.DataFrame) -> float | None:
    """First sample time of the capture phase (P&M: object in a manipulator's workspace)."""
    t = run.loc[run["phase"] == "capture", "t"]
    return float(t.iloc[0]) if len(t) else None


def thrust_magnitude(run: pd.DataFrame) -> np.ndarray:
    """|f| = hypot(f_x, f_y) of the planar spacecraft thrusters, N."""
    return np.hypot(run["u_f_x"].to_numpy(float), run["u_f_y"].to_numpy(float))


def joint_columns(run: pd.DataFrame) -> list[str]:
    """``u_<joint>`` columns of the run's robot (actuators that are joints)."""
    return [f"u_{n}" for n in robot_for(run).joint_names]


def _trapz(y, t) -> float:
    y, t = np.asarray(y, float), np.asarray(t, float)
    if len(t) < 2:
        return 0.0
    return float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(t)))


def run_measures(run: pd.DataFrame, end_effector: str = "arm1_ee") -> dict:
    """Monte-Carlo measures of one pm_capture run: peak EE error (m), thruster effort
    ∫|f| dt (N s), joint-torque peak max |u_joint| (N m)."""
    return {"peak_ee_err": float(np.nanmax(run[f"ee_pos_err_{end_effector}"].to_numpy(float))),
            "effort": _trapz(thrust_magnitude(run), run["t"]),
            "torque_peak": float(np.nanmax(np.abs(run[joint_columns(run)].to_numpy(float))))}


def monte_carlo_runs(df: pd.DataFrame) -> pd.DataFrame:
    """One row per pm_capture run of the uncertainty study (nominal planner, controllers
    MB1/MB2/TJ): its identity, status and measures (NaN for runs that did not end ok).
    The same (controller, level, seed) in two directories counts once."""
    idx = _index_of(df)
    if idx is None:
        return _monte_carlo_runs(df, None)
    if "monte_carlo_runs" not in idx.cache:
        idx.cache["monte_carlo_runs"] = _monte_carlo_runs(df, idx)
    return idx.cache["monte_carlo_runs"].copy()


def _monte_carlo_runs(df: pd.DataFrame, idx: _RunIndex | None) -> pd.DataFrame:
    keys = {"scenario.name": "pm_capture", **PM_NOMINAL}
    rows = []
    seen = set()
    if idx is not None:   # the same (run, rows) pairs as the groupby below, without copying the frame first
        mask = _mask(df, keys, idx.cache)
        groups = [(n, _rows(df, idx.positions[n][mask[idx.positions[n]]])) for n in idx.matching(keys)]
    else:
        sub = df[_mask(df, keys)] if not df.empty else df
        groups = sub.groupby("run", sort=True) if len(sub) else []
    for name, run in groups:
        ident = (str(run["controller_name"].iloc[0]), float(run["uncertainty_level"].iloc[0]),
                 int(run["uncertainty_seed"].iloc[0]))
        if ident[0] not in MC_CONTROLLERS or ident in seen:
            continue
        seen.add(ident)
        status = str(run["status"].iloc[0])
        row = {"run": name, "controller": ident[0], "level": ident[1], "seed": ident[2], "status": status}
        ok = status == "ok" and run["t"].notna().any()
        row.update(run_measures(run.sort_values("t")) if ok else
                   {"peak_ee_err": np.nan, "effort": np.nan, "torque_peak": np.nan})
        rows.append(row)
    return pd.DataFrame(rows, columns=["run", "controller", "level", "seed", "status", "peak_ee_err", "effort",
                                       "torque_peak"])


def monte_carlo_table(df: pd.DataFrame) -> pd.DataFrame:
    """Median and 95th percentile (linear interpolation between order statistics) of each
    measure per controller and uncertainty level, over the seeds whose run ended ok.
    Raises NotInDataset unless at least two levels were run."""
    runs = monte_carlo_runs(df)
    if runs.empty or runs["level"].nunique() < 2:
        raise NotInDataset("Monte-Carlo study: needs pm_capture runs (MB1/MB2/TJ, nominal planner) at two or "
                           f"more uncertainty levels (have {sorted(runs['level'].unique()) if len(runs) else []})")
    rows = []
    for (ctrl, level), grp in runs.groupby(["controller", "level"], sort=True):
        ok = grp[grp["status"] == "ok"]
        row = {"controller": ctrl, "level": float(level), "runs": len(grp), "ok": len(ok)}
        for m in ("peak_ee_err", "effort", "torque_peak"):
            vals = ok[m].to_numpy(float)
            row[f"{m}_median"] = float(np.median(vals)) if len(vals) else np.nan
            row[f"{m}_p95"] = float(np.percentile(vals, 95)) if len(vals) else np.nan
        rows.append(row)
    return pd.DataFrame(rows)


def _check_extra(key: str, data):
    """Raise ValueError naming the field when an extra file does not have its documented shape."""
    if key == "table1":
        rows = data.get("rows") if isinstance(data, dict) else None
        if not isinstance(rows, list) or not rows:
            raise ValueError("needs a non-empty list 'rows'")
        for i, r in enumerate(rows):
            for f in ("N", "tj_us", "mb1_us"):
                if not isinstance(r, dict) or not isinstance(r.get(f), (int, float)):
                    raise ValueError(f"rows[{i}].{f}: needs a number")
    elif key == "jstar_convergence":
        if not isinstance(data, dict):
            raise ValueError("needs an object with 'scales' and 'gaps'")
        s, g = data.get("scales"), data.get("gaps")
        if not isinstance(s, list) or not isinstance(g, list) or len(s) != len(g) or len(s) < 2:
            raise ValueError("'scales' and 'gaps' need to be lists of the same length (at least 2)")
        if not all(isinstance(x, (int, float)) for x in s + g):
            raise ValueError("'scales' and 'gaps' need numbers")
    return data


def load_extras(results_dir) -> tuple[dict, dict]:
    """The JSON files of the results root (:data:`EXTRA_FILES`).

    Returns (extras, problems): ``extras[key]`` is the parsed content or None; ``problems[key]``
    says why a file is missing or unusable."""
    root = Path(results_dir)
    extras, problems = {}, {}
    for key, fname in EXTRA_FILES.items():
        path = root / fname
        extras[key] = None
        if not path.exists():
            problems[key] = f"{fname}: not in this dataset"
            continue
        try:
            extras[key] = _check_extra(key, json.loads(path.read_text()))
        except (OSError, ValueError) as exc:
            problems[key] = f"{fname}: unusable ({exc})"
    return extras, problems
