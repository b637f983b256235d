"""The report of any sweep: what was swept, how each headline metric depends on it, and the
time series of one representative run per group — read from the run table
(:func:`freeflyer.load_run_table`) and the samples, whatever the robot, scenario or controller.

    from freeflyer.report.sweep import analyse_sweep
    sweep = analyse_sweep(run_table)          # axes, groups, statistics, representative runs

* **Swept parameters**: the parameter columns of the run schema
  (:func:`freeflyer.results.records.parameter_fields`) with more than one distinct value. A column
  named ``*_seed`` is a replication (the spread is taken over it), not an axis. A column that is
  a function of a swept column kept before it (``controller_kp_<group>`` follows ``controller_name``) is
  not an axis of its own: it is listed as following that column.
* **Groups**: the runs with the same values of every axis; the statistics of a metric in a group
  are over its runs that ended ``ok`` (median, quartiles, min and max over the seeds).
* **Representative run** of a group: the run whose headline metric is the group's median (the
  lower of the two middle ones for an even count), an ``ok`` run preferred over one that did not
  end ok, a run with samples over one without.

No Hydra and no pyplot here; figures are on the Agg canvas like the papers' (:mod:`.figures`).
"""
from __future__ import annotations

import math
import re
from itertools import combinations
from dataclasses import dataclass, field

import numpy as np
import pandas as pd
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from freeflyer.results import records

__all__ = ["SweepAnalysis", "analyse_sweep", "parameter_columns", "swept_parameters", "headline_metrics",
           "status_counts", "grouped_messages", "group_label", "fig_metric", "fig_time_series", "time_series_signals",
           "MAX_LINES"]

# Run-table doubles that are bookkeeping, not a measure of the maneuver.
_NOT_HEADLINE = ("t_end", "wall_time_s")
# Lines per time-series figure: beyond this a legend of colours stops being readable; more groups
# continue in a further figure.
MAX_LINES = 8
# Panels (combinations of the axes beyond x and colour) per metric figure; more are listed, not drawn.
MAX_PANELS = 12
DEG = 180.0 / np.pi


# ----------------------------------------------------------------------------- what was swept
def parameter_columns(table: pd.DataFrame) -> list[str]:
    """The parameter columns of the run schema present in ``table``, in schema order."""
    return [c for c, _, _ in records.parameter_fields() if c in table.columns]


def _dotted(column: str) -> str:
    """Config key of a parameter column (``uncertainty_level`` -> ``uncertainty.level``)."""
    for c, path, _ in records.parameter_fields():
        if c == column:
            return ".".join(path)
    return column


def _value(v):
    """A hashable, comparable form of a cell: lists and arrays as tuples, NaN and None as None."""
    if v is None or v is pd.NA:
        return None
    if isinstance(v, (list, tuple, np.ndarray)):
        return tuple(_value(x) for x in v)
    if isinstance(v, (float, np.floating)):
        return None if math.isnan(float(v)) else float(v)
    if isinstance(v, (np.integer,)):
        return int(v)
    if isinstance(v, np.bool_):
        return bool(v)
    return v


def _values(table: pd.DataFrame, column: str) -> list:
    return [_value(v) for v in table[column].tolist()]


def _is_replication(column: str) -> bool:
    return column == "seed" or column.endswith("_seed")


_NAMES = ("controller_name", "scenario_name", "robot_name")


def _priority(column: str, typed: set[str]) -> int:
    """Which of two columns that carry the same information is the axis: a name (controller,
    scenario, robot, then any other ``*_name``) before a column the user typed, before the rest."""
    if column in _NAMES:
        return _NAMES.index(column)
    return 3 if column.endswith("_name") else 4 if column in typed else 5


def _typed_columns(table: pd.DataFrame) -> set[str]:
    """Parameter columns named by the runs' overrides (``uncertainty.level=0.1`` -> ``uncertainty_level``)."""
    typed = set()
    if "overrides" not in table.columns:
        return typed
    for ovs in table["overrides"].tolist():
        for o in (list(ovs) if ovs is not None else []):
            key = str(o).split("=", 1)[0].lstrip("+~")
            typed.add(key.replace(".", "_"))
            typed.add(f"{key}_name")   # a config group (controller=tj) sets its name
    return typed


def _function_of(a: list, b: list) -> bool:
    """True when each value of ``a`` goes with one value of ``b`` (``b`` follows from ``a``)."""
    seen = {}
    for x, y in zip(a, b):
        if seen.setdefault(x, y) != y:
            return False
    return True


def swept_parameters(table: pd.DataFrame) -> tuple[list[str], list[str], dict[str, tuple[str, ...]]]:
    """(axes, replications, follows) of a run table.

    ``axes``: parameter columns with more than one distinct value, not seeds, not following from
    an axis kept before them; ``replications``: seed columns with more than one value;
    ``follows``: column -> the axes it is a function of (one axis, or the combination of the
    axes kept before it: ``controller_kp_<group>`` when each controller has its own gains).
    Runs whose config did not compose (all parameters null) are left out of the detection."""
    composed = table[table["robot_name"].notna()] if "robot_name" in table.columns else table
    typed = _typed_columns(composed)
    varying = []
    for c in parameter_columns(composed):
        vals = _values(composed, c)
        if len(set(vals)) > 1:
            varying.append((c, vals))
    replications = [c for c, _ in varying if _is_replication(c)]
    candidates = sorted([cv for cv in varying if not _is_replication(cv[0])],
                        key=lambda cv: _priority(cv[0], typed))
    axes, follows, kept = [], {}, []
    for c, vals in candidates:
        # the fewest kept axes it is a function of: one, two, else all of them
        subsets = [*combinations(kept, 1), *combinations(kept, 2), *([tuple(kept)] if len(kept) > 2 else [])]
        parent = next((tuple(k for k, _ in sub) for sub in subsets
                       if _function_of(list(zip(*[kv for _, kv in sub])), vals)), None)
        if parent is not None:
            follows[c] = parent
            continue
        kept.append((c, vals))
        axes.append(c)
    return axes, replications, follows


def headline_metrics(table: pd.DataFrame) -> list[tuple[str, str, str]]:
    """(column, unit, meaning) of every scalar measure of the run table with a finite value in
    some run, in the run table's order (``peak_ee_err`` first)."""
    params = set(parameter_columns(table))
    out = []
    for col, typ, meaning in records.run_table_columns():
        if typ != "double" or col in params or col in _NOT_HEADLINE or col not in table.columns:
            continue
        vals = pd.to_numeric(table[col], errors="coerce").to_numpy(float)
        if np.isfinite(vals).any():
            unit, _, what = meaning.partition(", ")
            out.append((col, unit.strip(), what.strip() or meaning))
    return out


# ----------------------------------------------------------------------------- summary
def status_counts(table: pd.DataFrame) -> list[tuple[str, int, str]]:
    """(status, runs, meaning) for every status present, in the order of :data:`records.STATUSES`."""
    counts = table["status"].value_counts().to_dict() if len(table) else {}
    order = [s for s in records.STATUSES if s in counts] + sorted(s for s in counts if s not in records.STATUSES)
    return [(s, int(counts[s]), records.STATUSES.get(s, ("unknown status", ""))[0]) for s in order]


_NUMBER = re.compile(r"[-+]?\d+(?:\.\d+)?(?:[eE][-+]?\d+)?")


def grouped_messages(table: pd.DataFrame) -> list[dict]:
    """The messages of the runs that did not end ok, grouped: runs whose messages differ only in
    their numbers (``t = 4.740 s`` / ``t = 4.735 s``) are one group. One dict per group:
    ``status``, ``pattern`` (numbers as ``#``), ``example`` (the first run's message),
    ``runs`` (ids), ordered by status then by size."""
    bad = table[table["status"] != "ok"]
    groups: dict[tuple[str, str], dict] = {}
    for run, status, message in zip(bad["run"], bad["status"], bad["message"].fillna("")):
        key = (str(status), _NUMBER.sub("#", str(message)))
        g = groups.setdefault(key, {"status": key[0], "pattern": key[1], "example": str(message), "runs": []})
        g["runs"].append(str(run))
    order = {s: i for i, s in enumerate(records.STATUSES)}
    return sorted(groups.values(), key=lambda g: (order.get(g["status"], 99), -len(g["runs"]), g["pattern"]))


# ----------------------------------------------------------------------------- groups
def _fmt_value(v) -> str:
    if v is None:
        return "—"
    if isinstance(v, float):
        return f"{v:g}"
    if isinstance(v, tuple):
        return "[" + ", ".join(_fmt_value(x) for x in v) + "]"
    return str(v)


def group_label(axes: list[str], key: tuple, skip=(), unset=True) -> str:
    """``controller.name=tj, uncertainty.level=0.1`` for a group's values (axes in ``skip`` left
    out; with ``unset`` False, also the axes this group leaves unset)."""
    parts = [f"{_dotted(a)}={_fmt_value(v)}" for a, v in zip(axes, key)
             if a not in skip and (unset or v is not None)]
    return ", ".join(parts) if parts else "all runs"


@dataclass
class SweepAnalysis:
    """What :func:`analyse_sweep` found (see the module doc).

    ``groups``: one row per group — the axis values, ``runs``, ``ok``, ``statuses`` (text), for each
    headline metric ``<m>_median/_q1/_q3/_min/_max`` over the ok runs, ``representative`` (run id or
    None) and ``representative_status``. ``roles``: x, colour (hue) and panel axes of the figures."""

    axes: list[str]
    replications: list[str]
    follows: dict[str, str]
    metrics: list[tuple[str, str, str]]
    headline: str | None
    groups: pd.DataFrame
    roles: dict = field(default_factory=dict)
    replication_values: dict = field(default_factory=dict)   # seed column -> its distinct values, sorted


def _numeric(table: pd.DataFrame, column: str) -> bool:
    vals = [v for v in _values(table, column) if v is not None]
    return bool(vals) and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in vals)


def _roles(table: pd.DataFrame, axes: list[str]) -> dict:
    """x: the numeric axis with the most values (else the first axis); hue: the first name axis
    left (controller, scenario, robot), else the next axis; panels: the rest."""
    rest = list(axes)
    numeric = [a for a in rest if _numeric(table, a)]
    x = max(numeric, key=lambda a: len(set(_values(table, a)))) if numeric else (rest[0] if rest else None)
    if x is not None:
        rest.remove(x)
    names = [a for a in rest if a.endswith("_name")]
    hue = names[0] if names else (rest[0] if rest else None)
    if hue is not None:
        rest.remove(hue)
    return {"x": x, "hue": hue, "panels": rest, "x_numeric": x in numeric}


def _representative(runs: pd.DataFrame, metric: str | None) -> pd.Series | None:
    """The run of ``runs`` (one group) whose ``metric`` is the median; ok over not ok, with
    samples over without (see the module doc)."""
    if runs.empty:
        return None
    has_samples = pd.to_numeric(runs["n_samples"], errors="coerce").fillna(0).to_numpy() > 0
    for pool in (runs[(runs["status"] == "ok").to_numpy() & has_samples], runs[has_samples], runs):
        if len(pool):
            break
    if metric is not None:
        vals = pd.to_numeric(pool[metric], errors="coerce")
        finite = pool[np.isfinite(vals.to_numpy(float))]
        if len(finite):
            ordered = finite.assign(_m=vals[finite.index]).sort_values(["_m", "run"], kind="stable")
            return ordered.iloc[(len(ordered) - 1) // 2]
    return pool.sort_values("run").iloc[0]


def analyse_sweep(table: pd.DataFrame) -> SweepAnalysis:
    """Axes, groups with their statistics, and representative runs of a run table."""
    composed = table[table["robot_name"].notna()] if "robot_name" in table.columns else table
    axes, reps, follows = swept_parameters(table)
    metrics = headline_metrics(composed)
    headline = metrics[0][0] if metrics else None
    rows = []
    keys = [tuple(_value(v) for v in row) for row in composed[axes].itertuples(index=False)] if axes else \
        [()] * len(composed)
    frame = composed.assign(_key=keys)
    for key, runs in (frame.groupby("_key", sort=False) if len(frame) else []):
        row = dict(zip(axes, key))
        ok = runs[runs["status"] == "ok"]
        row.update(_key=key, runs=len(runs), ok=len(ok),
                   statuses=", ".join(f"{n} {s}" for s, n, _ in status_counts(runs)))
        for m, _, _ in metrics:
            v = pd.to_numeric(ok[m], errors="coerce").to_numpy(float)
            v = v[np.isfinite(v)]
            q = np.percentile(v, [0, 25, 50, 75, 100]) if len(v) else [np.nan] * 5
            row.update({f"{m}_min": q[0], f"{m}_q1": q[1], f"{m}_median": q[2], f"{m}_q3": q[3], f"{m}_max": q[4],
                        f"{m}_n": len(v)})
        rep = _representative(runs, headline)
        row["representative"] = None if rep is None else str(rep["run"])
        row["representative_status"] = None if rep is None else str(rep["status"])
        rows.append(row)
    groups = pd.DataFrame(rows)
    if len(groups) and axes:
        order = sorted(range(len(groups)), key=lambda i: tuple(_sort_key(v) for v in groups["_key"].iloc[i]))
        groups = groups.iloc[order].reset_index(drop=True)
    rep_values = {r: sorted(set(_values(composed, r)), key=_sort_key) for r in reps}
    return SweepAnalysis(axes=axes, replications=reps, follows=follows, metrics=metrics, headline=headline,
                         groups=groups, roles=_roles(composed, axes), replication_values=rep_values)


def _sort_key(v):
    """Sort mixed values: None last, numbers by value, the rest by text."""
    if v is None:
        return (2, 0.0, "")
    if isinstance(v, (int, float)) and not isinstance(v, bool):
        return (0, float(v), "")
    return (1, 0.0, str(v))


# ----------------------------------------------------------------------------- figures
def _figure(fig_id: str, title: str, nrows: int, ncols: int, size, *, left=0.85, right=0.25, bottom=0.6, top=0.5,
            wspace=0.95, hspace=0.75, sharex=False):
    """A Figure on the Agg canvas with fixed margins (in inches) instead of a layout engine: the
    sweep's figures have the same kinds of labels every time, and the constrained layout costs
    about as much as drawing the figure (0.3-0.6 s each)."""
    w, h = size
    fig = Figure(figsize=size)
    FigureCanvasAgg(fig)
    fig.set_label(fig_id)
    fig.suptitle(title, fontsize=10, y=1.0 - 0.1 / h, va="top")
    aw = (w - left - right - (ncols - 1) * wspace) / ncols
    ah = (h - bottom - top - (nrows - 1) * hspace) / nrows
    axes = fig.subplots(nrows, ncols, squeeze=False, sharex=sharex,
                        gridspec_kw=dict(left=left / w, right=1 - right / w, bottom=bottom / h, top=1 - top / h,
                                         wspace=wspace / aw, hspace=hspace / ah))
    return fig, axes.ravel()


def _panel_keys(sweep: SweepAnalysis) -> list[tuple]:
    panels = sweep.roles["panels"]
    if not panels or sweep.groups.empty:
        return [()]
    keys = []
    for _, g in sweep.groups.iterrows():
        k = tuple(g[a] for a in panels)
        if k not in keys:
            keys.append(k)
    return keys


def _in_panel(sweep: SweepAnalysis, key: tuple) -> pd.DataFrame:
    g = sweep.groups
    for a, v in zip(sweep.roles["panels"], key):
        g = g[[_value(x) == v for x in g[a]]]
    return g


def fig_metric(sweep: SweepAnalysis, metric: str, unit: str, meaning: str) -> Figure:
    """``metric`` against the swept parameters: x the first role's values, one colour per value of
    the hue axis, one panel per combination of the other axes. Marker: the median over the ok
    runs of the group (the seeds); thick bar: the quartiles; thin bar: min to max."""
    roles = sweep.roles
    x_axis, hue = roles["x"], roles["hue"]
    panel_keys = _panel_keys(sweep)[:MAX_PANELS]
    ncols = min(3, len(panel_keys))
    nrows = math.ceil(len(panel_keys) / ncols)
    by = " × ".join(_dotted(a) for a in (x_axis, hue) if a)
    fig, axs = _figure(f"sweep_{metric}", f"{metric} by {by}" if by else metric, nrows, ncols,
                       size=(max(6.4, min(4.2 * ncols, 12.0)), 3.0 * nrows + 0.5 + (0.25 if panel_keys[0] else 0)),
                       top=0.5 + (0.25 if panel_keys[0] else 0))
    hues = list(dict.fromkeys(sweep.groups[hue])) if hue else [None]
    hues = sorted(hues, key=_sort_key)
    xs_all = sorted(dict.fromkeys(sweep.groups[x_axis]), key=_sort_key) if x_axis else [None]
    numeric = roles["x_numeric"]
    if numeric:
        finite = [v for v in xs_all if v is not None]
        step = min(np.diff(finite)) if len(finite) > 1 else 1.0
    else:
        step = 1.0
    width = 0.08 * step   # side-by-side offset of the colours at one x, so their bars do not overlap
    positives, drawn = [], []   # drawn: the panels with a positive value (only those can be log-scaled)
    for ax, key in zip(axs, panel_keys):
        n_before = len(positives)
        groups = _in_panel(sweep, key)
        for k, h in enumerate(hues):
            g = groups if h is None else groups[[_value(v) == h for v in groups[hue]]]
            if not np.isfinite(g[f"{metric}_median"].to_numpy(float)).any():
                continue   # no ok run of this colour in this panel: not in its legend either
            if x_axis:
                g = g.iloc[sorted(range(len(g)), key=lambda i: _sort_key(g[x_axis].iloc[i]))]
                xv = [xs_all.index(v) if not numeric else v for v in g[x_axis]]
            else:
                xv = [0.0] * len(g)
            x = np.asarray([np.nan if v is None else float(v) for v in xv]) + (k - (len(hues) - 1) / 2) * width
            med = g[f"{metric}_median"].to_numpy(float)
            q1, q3 = g[f"{metric}_q1"].to_numpy(float), g[f"{metric}_q3"].to_numpy(float)
            lo, hi = g[f"{metric}_min"].to_numpy(float), g[f"{metric}_max"].to_numpy(float)
            color = f"C{k % 10}"
            label = _fmt_value(h) if h is not None else "median"
            ax.vlines(x, lo, hi, color=color, lw=0.9, label="_min-max")
            ax.vlines(x, q1, q3, color=color, lw=4.0, alpha=0.6, label="_quartiles")
            ax.plot(x, med, "o-" if numeric else "o", color=color, ms=5, lw=1.0, label=label)
            positives += [v for v in np.concatenate([lo, hi]) if np.isfinite(v) and v > 0]
        if len(positives) > n_before:
            drawn.append(ax)
        if not ax.get_lines():
            ax.text(0.5, 0.5, "no run ended ok", ha="center", va="center", transform=ax.transAxes, color="0.4")
        ax.margins(x=0.12)
        if x_axis:
            ax.set_xlabel(_dotted(x_axis) + _unit_of(x_axis))
            if not numeric:
                ax.set_xticks(range(len(xs_all)), [_fmt_value(v) for v in xs_all])
            elif len(xs_all) <= 12:
                ax.set_xticks([float(v) for v in xs_all if v is not None])
        else:
            ax.set_xticks([0.0], ["all runs"])
            ax.set_xlabel("group (–)")
        ax.set_ylabel(f"{metric} ({unit})")
        if key:
            ax.set_title(group_label(roles["panels"], key), fontsize=8)
        ax.grid(True, alpha=0.3)
        if hue and ax.get_lines():
            ax.legend(fontsize=7, title=_dotted(hue), title_fontsize=7)
    if positives and max(positives) / min(positives) > 100.0:
        for ax in drawn:
            ax.set_yscale("log")
    for ax in axs[len(panel_keys):]:
        ax.set_visible(False)
    return fig


def _unit_of(column: str) -> str:
    """`` (unit)`` of a config key where its name says it (``_deg``, ``t_final``), else ``(–)``:
    the config's own value, as typed."""
    if column.endswith("_deg"):
        return " (deg)"
    if column.endswith(("_t_final", "_t_f", "_duration", "_time")):
        return " (s)"
    if column.endswith("_rate"):
        return " (Hz)"
    return " (–)"


def _own_columns(run: pd.DataFrame, cols: list[str]) -> list[str]:
    """The columns of ``cols`` this run has values in (the samples of several scenario kinds read
    together have each other's columns, all NaN)."""
    return [c for c in cols if np.isfinite(run[c].to_numpy(float)).any()]


def _norm(run: pd.DataFrame, prefix: str):
    cols = _own_columns(run, [c for c in run.columns if c.startswith(prefix) and len(c) == len(prefix) + 1])
    if not cols:
        return None
    return np.sqrt(np.sum(run[cols].to_numpy(float) ** 2, axis=1))


def _max_over(run: pd.DataFrame, cols: list[str], absolute=False):
    cols = _own_columns(run, cols)
    if not cols:
        return None
    x = run[cols].to_numpy(float)
    x = np.abs(x) if absolute else x
    with np.errstate(all="ignore"):
        return np.where(np.isfinite(x).any(axis=1), np.nanmax(np.where(np.isfinite(x), x, -np.inf), axis=1), np.nan)


def time_series_signals(run: pd.DataFrame) -> dict[str, tuple[str, np.ndarray]]:
    """The signals of one run's samples that a time-series figure shows (those it has):
    key -> (axis label with unit, (n,) values). The same reductions as the run table's metrics
    (:func:`freeflyer.results.records.run_metrics`): max over end effectors, |f|, |n|, max |τ|."""
    ee = [c for c in run.columns if c.startswith("ee_pos_err_")]
    joints = [c for c in run.columns if c.startswith("u_") and not c.startswith(("u_f_", "u_n_"))]
    lc = _norm(run, "lc_")
    out = {"ee_err": ("EE position error, max over EEs (m)", _max_over(run, ee)),
           "thrust": ("thrust |f| (N)", _norm(run, "u_f_")),
           "base_torque": ("base torque |n| (N m)", _norm(run, "u_n_")),
           "joint_torque": ("joint torque, max |τ| over joints (N m)", _max_over(run, joints, absolute=True)),
           "attitude": ("spacecraft attitude error (deg)",
                        run["sc_att_err"].to_numpy(float) * DEG if "sc_att_err" in run.columns else None),
           "counter_momentum": ("counter momentum |L_c| (N m s)", lc)}
    return {k: (label, v) for k, (label, v) in out.items() if v is not None and np.isfinite(v).any()}


def fig_time_series(fig_id: str, title: str, runs: list[tuple[str, pd.DataFrame]]) -> Figure:
    """Time series of a few runs (``(legend label, samples sorted by t)``), one panel per signal
    any of them has (:func:`time_series_signals`), one colour per run; EE error on a log axis
    when it spans more than two decades."""
    signals = [(label, time_series_signals(run), run) for label, run in runs]
    keys = [k for k in ("ee_err", "thrust", "base_torque", "joint_torque", "attitude", "counter_momentum")
            if any(k in s for _, s, _ in signals)]
    if not keys:
        keys = []
    n = max(len(keys), 1)
    ncols = 2 if n > 2 else 1
    nrows = math.ceil(n / ncols)
    legend_in = 0.2 * len(runs) + 0.15   # one line per run, below the panels
    fig, axs = _figure(fig_id, title, nrows, ncols,
                       size=(10.0 if ncols == 2 else 6.5, 2.1 * nrows + 0.55 * (nrows - 1) + 1.05 + legend_in),
                       sharex=True, hspace=0.55, top=0.45, bottom=0.6 + legend_in)
    for ax, key in zip(axs, keys):
        vals = []
        for k, (label, sig, run) in enumerate(signals):
            if key not in sig:
                continue
            ylabel, y = sig[key]
            ax.plot(run["t"].to_numpy(float), y, color=f"C{k % 10}", lw=1.2, label=label)
            vals.append(y[np.isfinite(y) & (y > 0)])
            ax.set_ylabel(ylabel, fontsize=8)
        pos = np.concatenate(vals) if vals else np.array([])
        if key == "ee_err" and len(pos) and pos.max() / pos.min() > 100.0:
            ax.set_yscale("log")
            ax.set_ylim(bottom=0.5 * pos.min())   # an exact zero (the first sample) is off a log axis
        ax.grid(True, alpha=0.3)
    for ax in axs[len(keys):]:
        ax.set_visible(False)
    for ax in axs[max(len(keys) - ncols, 0):len(keys)]:
        ax.set_xlabel("t (s)")
        ax.xaxis.set_tick_params(labelbottom=True)
    if keys:
        handles, labels = {}, []
        for ax in axs[:len(keys)]:
            for line in ax.get_lines():
                handles.setdefault(line.get_label(), line)
        fig.legend(list(handles.values()), list(handles), loc="lower left", fontsize=7, frameon=False,
                   bbox_to_anchor=(0.0, 0.0), borderaxespad=0.3)
    else:
        axs[0].text(0.5, 0.5, "no signals in these runs' samples", ha="center", va="center",
                    transform=axs[0].transAxes)
        axs[0].set_xlabel("t (s)")
        axs[0].set_ylabel("(–)")
    return fig
