"""The generated report: ``render_report(results_dir, out_dir)`` writes

* ``out_dir/index.html`` — self-contained (figures embedded as base64; PNG/SVG/GIF also beside it),
* ``out_dir/report.md`` — the same content in Markdown, figures linked,
* ``out_dir/claims.json`` — the claims list (:func:`freeflyer.report.claims`),
* ``out_dir/figures/<id>.png|svg`` and ``figures/pm_fig4b.gif``,
* ``out_dir/configs/<run>.yaml`` — each run's resolved config,
* ``out_dir/sweep.json`` — the sweep's axes and per-group statistics (:mod:`freeflyer.report.sweep`).

The page opens with the report of the sweep itself, for any results folder (runs by status,
grouped messages, swept parameters, each headline metric against them, time series of the
representative runs), then the papers' claims and figures as far as their runs are there.
Every file is written to a temporary name and renamed into place. A figure or claim whose runs
are not in the dataset is listed as "not in this dataset" with the reason.
"""
from __future__ import annotations

import base64
import datetime as _dt
import html
import json
import math
import os
import re
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from urllib.parse import quote

import numpy as np
import pandas as pd

from freeflyer.results.dataset import find_runs, load_results, load_run_table
from .animation import animate_pm4b
from .claims import claims as compute_claims
from .data import NotInDataset, index_runs, load_extras, monte_carlo_table
from .figures import FIGURES, save_figure
from .io import write_text_atomic
from .sweep import (MAX_LINES, analyse_sweep, fig_metric, fig_time_series, group_label, grouped_messages,
                    status_counts)

__all__ = ["render_report", "RenderResult", "scan_runs", "dataset_problems"]

GIF_NAME = "pm_fig4b.gif"
_ID_KEYS = ("scenario.name", "controller.name", "controller.attitude_mode", "uncertainty.level", "uncertainty.seed",
            "planner.decel_ratio", "planner.grasp_misalignment_deg")


@dataclass
class RenderResult:
    """What :func:`render_report` wrote: the index path, the figures made and the ones missing."""

    out_dir: Path
    index: Path
    figures: list[str] = field(default_factory=list)
    missing: dict[str, str] = field(default_factory=dict)
    claims: list[dict] = field(default_factory=list)
    runs: list[dict] = field(default_factory=list)
    sweep_figures: list[str] = field(default_factory=list)   # figures of the sweep itself (any results folder)
    sweep: object = None   # the SweepAnalysis (freeflyer.report.sweep) the sweep figures show
    generated: str = ""    # ISO time the report states it was generated (its STAMP says the same)


def _jsonable(x):
    if isinstance(x, dict):
        return {str(k): _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    if isinstance(x, (np.floating, float)):
        return None if not math.isfinite(float(x)) else float(x)
    if isinstance(x, np.integer):
        return int(x)
    if isinstance(x, np.bool_):
        return bool(x)
    return x


def scan_runs(root: Path) -> list[dict]:
    """Every run of the results folder ``root`` (its run records) with status, message, identity,
    config and provenance; ``corrupt`` for an unreadable record, ``incomplete`` for samples
    without a record (an interrupted run)."""
    from freeflyer.results import records
    from freeflyer.results.dataset import _orphans

    runs = []
    paths = find_runs(root)
    for path in paths:
        entry = {"run": path.stem, "status": "corrupt", "message": "", "config": None, "git_commit": None,
                 "package_versions": None, "date": None}
        try:
            rec = records.read_record(path)
        except Exception as exc:  # noqa: BLE001 -- any unreadable record is reported, not read
            entry["message"] = f"{path.relative_to(root)}: {type(exc).__name__}: {exc}"
        else:
            try:
                versions = json.loads(rec.get("package_versions") or "{}")
            except ValueError:
                versions = {"raw": rec.get("package_versions")}
            finished = rec.get("finished_at")
            entry.update(status=rec["status"], message=rec.get("message") or "", config=rec.get("config") or None,
                         git_commit=rec.get("git_commit"), package_versions=versions,
                         date=finished.isoformat(timespec="seconds") if finished is not None else None)
            entry.update({k: rec.get(k.replace(".", "_")) for k in _ID_KEYS})
        runs.append(entry)
    for orphan in _orphans(Path(root), paths):
        runs.append({"run": orphan.stem, "status": "incomplete",
                     "message": f"{orphan.relative_to(root)}: samples without a run record (not finished or interrupted)",
                     "config": None, "git_commit": None, "package_versions": None, "date": None})
    return sorted(runs, key=lambda r: r["run"])


def _first_line(text: str, limit: int = 160) -> str:
    line = str(text).strip().splitlines()[0] if str(text).strip() else ""
    return line if len(line) <= limit else line[: limit - 1] + "…"


def dataset_problems(root) -> list[str]:
    """One line per problem of the results folder ``root`` that a report would leave out: a run
    record that cannot be read, samples without a run record (an interrupted run), a samples file
    missing, unreadable or not matching its record; or no run record at all. Empty when the folder
    is sound. Raises :class:`freeflyer.results.dataset.DatasetError` for a folder that is not a
    results folder of this layout (its message says what it is)."""
    import pyarrow.parquet as pq

    from freeflyer.results import records
    from freeflyer.results.dataset import _orphans

    root = Path(root)
    paths = find_runs(root)
    problems = [f"{o.relative_to(root)}: samples without a run record (interrupted, or still running)"
                for o in _orphans(root, paths)]
    for path in paths:
        rel = path.relative_to(root)
        try:
            rec = records.read_record(path)
        except Exception as exc:  # noqa: BLE001 -- any unreadable record is one problem
            problems.append(f"{rel}: corrupt run record ({type(exc).__name__}: {_first_line(exc)})")
            continue
        if not rec.get("n_samples"):
            continue
        samples = root / str(rec.get("samples_path") or "")
        try:
            meta = pq.read_metadata(samples)
            names = ",".join(meta.schema.to_arrow_schema().names)
        except Exception as exc:  # noqa: BLE001
            problems.append(f"{samples.relative_to(root) if samples.is_relative_to(root) else samples}: samples "
                            f"missing or unreadable ({type(exc).__name__}: {_first_line(exc)})")
            continue
        if meta.num_rows != rec["n_samples"] or names != rec.get("samples_columns"):
            problems.append(f"{samples.relative_to(root)}: samples do not match the run record ({meta.num_rows} rows, "
                            f"the record says {rec['n_samples']})")
    if not paths:
        problems.append(f"{root}: no run records ({records.RUNS_DIR}/robot=*/scenario=*/controller=*/*.parquet): "
                        "nothing to report")
    return problems


def _fmt(v) -> str:
    if v is None:
        return "—"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, (float, np.floating)):
        return "—" if not math.isfinite(float(v)) else f"{float(v):.3g}"
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_fmt(x) for x in v) + "]"
    return str(v)


# Unit suffixes of the claims' measured names (claims.py names each number with its unit),
# longest first: ``tj_peak_Nm`` -> ("tj peak", "N m").
_UNIT_SUFFIXES = (("_Nms_s", "N m s · s"), ("_Nms", "N m s"), ("_Nm", "N m"), ("_Ns", "N s"), ("_N", "N"),
                  ("_mm", "mm"), ("_us", "µs"), ("_m", "m"), ("_rad", "rad"), ("_deg", "°"), ("_s", "s"))


def _measured_items(m) -> list[tuple[str, str]]:
    """(name, value with unit) of each measured number, for reading: ``tj_peak_Nm = 0.78690...``
    -> ("tj peak", "0.787 N m"); lists of numbers as [a, b, ...], text as is."""
    if not m:
        return []
    out = []
    for key, v in m.items():
        name, unit = str(key), ""
        for suffix, u in _UNIT_SUFFIXES:
            if name.endswith(suffix) and len(name) > len(suffix):
                name, unit = name[: -len(suffix)], u
                break
        value = v if isinstance(v, str) else _fmt(v)
        out.append((name.replace("_", " "), f"{value} {unit}".strip() if value != "—" else value))
    return out


def _fmt_measured(m) -> list[str]:
    return [f"{k}: {v}" for k, v in _measured_items(m)]


def _verdict(h) -> str:
    return "—" if h is None else ("holds" if h else "does not hold")


# ------------------------------------------------------------------------- tables (rows of strings)
def _claims_rows(cl):
    return [[c["id"], c["paper"], c["claim"], c["paper_value"] or "—", "; ".join(_fmt_measured(c["measured"])) or "—",
             _verdict(c["holds"]), c["note"] + (f" {'Why it does not hold' if c['holds'] is False else 'Note'}: "
                                                  f"{c['explanation']}" if c["explanation"] else "")]
            for c in cl]


_CLAIM_HEAD = ["id", "paper", "claim", "paper's words", "measured", "verdict", "rule / note"]
_CLAIM_HEAD_HTML = ["id", "verdict", "claim", "measured", "figure", "paper", "paper's words", "rule / note"]


def _mc_rows(table):
    rows = []
    for _, r in table.iterrows():
        rows.append([r["controller"].upper(), f"{r['level'] * 100:g}", f"{r['ok']}/{r['runs']}",
                     _fmt(r["peak_ee_err_median"] * 1e3), _fmt(r["peak_ee_err_p95"] * 1e3),
                     _fmt(r["effort_median"]), _fmt(r["effort_p95"]),
                     _fmt(r["torque_peak_median"]), _fmt(r["torque_peak_p95"])])
    return rows


_MC_HEAD = ["controller", "level (%)", "runs ok/total", "peak EE err median (mm)", "95th pct (mm)",
            "effort ∫|f|dt median (N s)", "95th pct (N s)", "joint-torque peak median (N m)", "95th pct (N m)"]


def _table1_rows(data):
    """Operation counts per step (Table I's measure) and, where measured, the wall time (secondary)."""
    wall = {r["N"]: r for r in data.get("rows", [])}
    rows = []
    for r in sorted(data.get("operations", []), key=lambda r: (r["family"], r["N"])):
        N = r["N"]
        w = wall.get(N) if r["family"] == "planar" else None
        rows.append([r["family"], str(N), f'{r["table_tj_mul"]} / {r["table_tj_add"]}',
                     f'{r["law_tj_mul"]} / {r["law_tj_add"]}', str(r["step_tj_mul"]),
                     f'{r["table_mb1_mul"]} / {r["table_mb1_add"]}', f'{r["law_mb1_mul"]} / {r["law_mb1_add"]}',
                     (f'{r["law_mb1_eq23_mul"]} / {r["law_mb1_eq23_add"]}' if "law_mb1_eq23_mul" in r else "—"),
                     str(r["step_mb1_mul"]), _fmt(r["step_mb1_mul"] / r["step_tj_mul"]),
                     _fmt(w["tj_us"]) if w else "—", _fmt(w["mb1_us"]) if w else "—"])
    return rows


_T1_HEAD = ["family", "N", "TJ mults / adds, Table I", "TJ law graph (counted)", "TJ whole step mults (counted)",
            "MB1 mults / adds, Table I", "MB1 law graph (counted)", "MB1 Eq. 23 literal (counted)",
            "MB1 whole step mults (counted)", "whole step MB1/TJ",
            "TJ wall (µs)", "MB1 wall (µs)"]


def _selfcheck_rows(data):
    checks, limits = data.get("checks"), data.get("limits", {}) or {}
    if not isinstance(checks, dict):
        return None
    rows = []
    for robot, vals in checks.items():
        if not isinstance(vals, dict):
            continue
        for k, v in vals.items():
            lim = limits.get(k)
            verdict = "—" if lim is None or not isinstance(v, (int, float)) else ("ok" if v <= lim else "FAIL")
            rows.append([robot, k, _fmt(v) if not isinstance(v, (int, float)) else f"{v:.3e}",
                         "—" if lim is None else f"{lim:g}", verdict])
    return rows


_SC_HEAD = ["robot", "check", "value", "limit", "verdict"]


def _run_rows(runs, counts):
    rows = []
    for r in runs:
        n, t_end = counts.get(r["run"], (0, None))
        rows.append([r["run"], r["status"], r.get("scenario.name") or "—", r.get("controller.name") or "—",
                     _fmt(r.get("uncertainty.level")), _fmt(r.get("uncertainty.seed")),
                     _fmt(r.get("planner.decel_ratio")), _fmt(r.get("planner.grasp_misalignment_deg")),
                     str(n), _fmt(t_end), r["message"] or ""])
    return rows


_RUN_HEAD = ["run", "status", "scenario", "controller", "level", "seed", "decel ratio", "misalign (deg)",
             "samples", "t end (s)", "message"]


def _config_name(run: str) -> str:
    return (run.replace("/", "__").replace(os.sep, "__") or "root") + ".yaml"



# ------------------------------------------------------------------------- the sweep itself
def _safe(text: str) -> str:
    """A figure id / anchor from a config value (letters, digits, ``_.-``)."""
    return re.sub(r"[^A-Za-z0-9_.-]", "_", str(text))


def _sweep_figures(sweep, df, fig_dir: Path, formats) -> list[dict]:
    """Draw and save the sweep's figures: one per headline metric against the swept parameters,
    then the time series of the representative runs (one figure per value of the colour axis,
    at most :data:`MAX_LINES` groups each). Returns {id, caption, kind, groups} per figure."""
    made = []
    if sweep is None or sweep.groups.empty:
        return made
    roles = sweep.roles
    x_name = roles["x"] and _dotted_of(roles["x"])
    hue_name = roles["hue"] and _dotted_of(roles["hue"])
    seeds = ", ".join(_dotted_of(r) for r in sweep.replications) or "the runs of each group"
    for metric, unit, meaning in sweep.metrics:
        if not np.isfinite(sweep.groups[f"{metric}_median"].to_numpy(float)).any():
            continue   # no ok run has it
        fig = fig_metric(sweep, metric, unit, meaning)
        fid = f"sweep_{metric}"
        save_figure(fig, fig_dir, fid, formats=formats)
        against = (f" against {x_name}" if x_name else "") + (f", one colour per {hue_name}" if hue_name else "") + \
            (f", one panel per {', '.join(_dotted_of(a) for a in roles['panels'])}" if roles["panels"] else "")
        made.append({"id": fid, "kind": "metric", "caption": f"{metric} ({unit}): {meaning}{against}. Marker: the "
                     f"median over the ok runs of a group ({seeds}); thick bar: quartiles; thin bar: min to max."})
    reps = sweep.groups[sweep.groups["representative"].notna()]
    if reps.empty:
        return made
    want = set(reps["representative"])
    sub = df[df["run"].isin(want) & df["t"].notna()] if len(df) and "t" in df.columns else df.iloc[:0]
    samples = {run: frame.sort_values("t", kind="stable") for run, frame in sub.groupby("run", sort=False)}
    hue = roles["hue"]
    splits = {}
    for _, g in reps.iterrows():
        splits.setdefault(g[hue] if hue else None, []).append(g)
    for hv, rows in splits.items():
        rows = [r for r in rows if r["representative"] in samples]
        for start in range(0, len(rows), MAX_LINES):
            chunk = rows[start:start + MAX_LINES]
            lines = []
            for r in chunk:
                label = group_label(sweep.axes, r["_key"], skip=(hue,) if hue else (), unset=False)
                status = r["representative_status"]
                lines.append((f"{label} · {r['representative']}" + ("" if status == "ok" else f" ({status})"),
                              samples[r["representative"]]))
            part = f"_{start // MAX_LINES + 1}" if len(rows) > MAX_LINES else ""
            fid = _safe(f"sweep_runs_{hue}_{hv}{part}" if hue else f"sweep_runs{part}")
            which = f"{hue_name}={hv}" if hue else "all groups"
            title = f"Representative runs, {which}: the median run of each group by {sweep.headline}"
            fig = fig_time_series(fid, title, lines)
            save_figure(fig, fig_dir, fid, formats=formats)
            made.append({"id": fid, "kind": "runs", "groups": [r["representative"] for r in chunk],
                         "caption": f"{title} ({seeds}; an ok run preferred over one that did not end ok): "
                         "end-effector position error (max over end effectors), thrust |f|, base torque |n|, "
                         "joint torque max |τ|, attitude error — the panels the runs' samples have."})
    return made


def _dotted_of(column: str) -> str:
    from .sweep import _dotted

    return _dotted(column)


def _sweep_json(sweep) -> dict | None:
    if sweep is None:
        return None
    groups = sweep.groups.drop(columns=["_key"], errors="ignore")
    return {"axes": [_dotted_of(a) for a in sweep.axes], "replications": [_dotted_of(r) for r in sweep.replications],
            "follows": {_dotted_of(k): [_dotted_of(x) for x in v] for k, v in sweep.follows.items()},
            "headline_metric": sweep.headline, "metrics": [m for m, _, _ in sweep.metrics],
            "groups": [{k: (list(v) if isinstance(v, tuple) else v) for k, v in row.items()}
                       for row in groups.to_dict(orient="records")]}


def _axis_values(table_groups, axis) -> str:
    from .sweep import _fmt_value, _sort_key

    vals = sorted(dict.fromkeys(table_groups[axis]), key=_sort_key)
    return ", ".join(_fmt_value(v) for v in vals)


def _swept_rows(ctx):
    sweep = ctx["result"].sweep
    roles = sweep.roles
    rows = []
    for a in sweep.axes:
        role = ("x axis" if a == roles["x"] else "colour" if a == roles["hue"] else "panels")
        rows.append([_dotted_of(a), role, _axis_values(sweep.groups, a)])
    for rcol in sweep.replications:
        vals = sweep.replication_values.get(rcol, [])
        rows.append([_dotted_of(rcol), "replication (the spread over it)",
                     f"{len(vals)} values: " + ", ".join(str(v) for v in vals[:12]) + (" …" if len(vals) > 12 else "")])
    for c, parent in sweep.follows.items():
        rows.append([_dotted_of(c), "follows " + " × ".join(_dotted_of(x) for x in parent), "—"])
    return rows


_SWEPT_HEAD = ["parameter", "role", "values"]


def _group_rows(ctx, link=True):
    sweep = ctx["result"].sweep
    m = sweep.headline
    unit = next((u for c, u, _ in sweep.metrics if c == m), "")
    fig_of = {g: f["id"] for f in ctx["sweep_figs"] if f["kind"] == "runs" for g in f["groups"]}
    rows = []
    for _, g in sweep.groups.iterrows():
        from .sweep import _fmt_value

        row = [_fmt_value(g[a]) for a in sweep.axes]
        row += [f"{g['ok']}/{g['runs']}", g["statuses"]]
        if m:
            row.append(f"{_fmt(g[f'{m}_median'])} [{_fmt(g[f'{m}_q1'])} – {_fmt(g[f'{m}_q3'])}] {unit}"
                       if g[f"{m}_n"] else "—")
        rep = g["representative"]
        rows.append((row, rep, fig_of.get(rep), g["representative_status"]))
    head = [_dotted_of(a) for a in sweep.axes] + ["runs ok/total", "statuses"]
    if m:
        head.append(f"{m}: median [quartiles]")
    head.append("representative run")
    return head, rows


def _metric_summary(ctx) -> str:
    sweep = ctx["result"].sweep
    return ", ".join(m for m, _, _ in sweep.metrics) or "none"

# ------------------------------------------------------------------------- HTML and Markdown
def _html_table(head, rows, cls=""):
    e = html.escape
    out = [f'<table class="{cls}"><thead><tr>' + "".join(f"<th>{e(h)}</th>" for h in head) + "</tr></thead><tbody>"]
    for row in rows:
        out.append("<tr>" + "".join(f"<td>{e(str(c))}</td>" for c in row) + "</tr>")
    out.append("</tbody></table>")
    return "\n".join(out)


def _md_cell(c) -> str:
    return str(c).replace("|", "\\|").replace("\n", " ")


def _md_table(head, rows):
    out = ["| " + " | ".join(_md_cell(h) for h in head) + " |", "|" + "---|" * len(head)]
    out += ["| " + " | ".join(_md_cell(c) for c in row) + " |" for row in rows]
    return "\n".join(out)


_CSS = """body{font-family:sans-serif;max-width:1200px;margin:2em auto;padding:0 1em;color:#222;line-height:1.35}
.scroll{overflow-x:auto;max-width:100%;-webkit-overflow-scrolling:touch}
table{border-collapse:collapse;margin:1em 0;font-size:0.85em}th,td{border:1px solid #ccc;padding:3px 6px;
vertical-align:top;text-align:left}th{background:#f0f0f0}figure{margin:2em 0}img{max-width:100%;height:auto}
table.claims td:nth-child(3),table.claims td:nth-child(8){min-width:13em}
table.claims td:nth-child(7){min-width:9em}table.unjudged td:nth-child(4){min-width:14em}
dl.measured{display:grid;grid-template-columns:auto auto;gap:0 0.6em;margin:0;min-width:14em}
dl.measured dt{color:#555}dl.measured dd{margin:0;font-variant-numeric:tabular-nums;white-space:nowrap}
.figgrid{display:grid;grid-template-columns:repeat(auto-fill,minmax(min(100%,480px),1fr));gap:0 1.5em}
.figgrid figure{margin:1em 0}
nav.toc{background:#f7f7f7;border:1px solid #ddd;padding:0.4em 1em;display:inline-block}
nav.toc ul{margin:0.2em 0;padding-left:1.2em}
figcaption{font-size:0.9em;color:#333}.holds{color:#060}.fails{color:#a00}pre{background:#f7f7f7;padding:0.5em;
overflow-x:auto;font-size:0.8em}.missing{color:#a60}h2{border-bottom:1px solid #ddd;margin-top:1.6em}
@media (max-width:700px){body{margin:0.5em auto;padding:0 0.5em}h1{font-size:1.4em}}"""


def render_report(results_dir, out_dir, *, gif_frames: int = 48, formats=("png", "svg"),
                  sweep_formats=("png",)) -> RenderResult:
    """Render the report of the runs under ``results_dir`` into ``out_dir`` (see module doc).

    Works on partial datasets: figures and claims whose runs are missing are listed as
    "not in this dataset"; incomplete or corrupt run directories are listed, not read.
    ``formats``: of the papers' figures; ``sweep_formats``: of the sweep's own figures (PNG only
    by default: there is one per headline metric and per colour of the sweep, and the SVG of each
    doubles its drawing time — the 100-run report stays within 20 s).
    Raises FileNotFoundError if ``results_dir`` is not a directory."""
    root = Path(results_dir)
    if not root.is_dir():
        raise FileNotFoundError(f"{root}: not a results directory")
    out = Path(out_dir)
    fig_dir = out / "figures"
    fig_dir.mkdir(parents=True, exist_ok=True)
    generated = _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")

    runs = scan_runs(root)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")   # incomplete/corrupt runs are listed from scan_runs
        df = index_runs(load_results(root, on_error="skip"))   # the figures and claims select its runs often
    extras, extra_problems = load_extras(root)
    counts = {}
    if not df.empty:
        g = df.groupby("run")["t"]
        counts = {k: (int(n), None if not np.isfinite(m) else float(m)) for k, n, m in
                  zip(g.count().index, g.count().to_numpy(), g.max().to_numpy(float))}

    result = RenderResult(out_dir=out, index=out / "index.html", runs=runs)
    captions = {}
    for spec in FIGURES:
        captions[spec.id] = spec.caption
        try:
            fig = spec.build(df, extras)
        except NotInDataset as exc:
            result.missing[spec.id] = str(exc)
            for fmt in ("png", "svg"):
                (fig_dir / f"{spec.id}.{fmt}").unlink(missing_ok=True)   # no stale figure from an earlier render
            continue
        save_figure(fig, fig_dir, spec.id, formats=formats)
        result.figures.append(spec.id)
    for fig_id, key in (("pm_table1", "table1"), ("uy_jstar", "jstar_convergence")):
        if fig_id in result.missing and key in extra_problems:
            result.missing[fig_id] = extra_problems[key]   # says "unusable (...)" when the file is broken
    gif = fig_dir / GIF_NAME
    try:
        animate_pm4b(df, gif, frames=gif_frames)
        has_gif = True
    except NotInDataset as exc:
        result.missing["pm_fig4b_gif"] = str(exc)
        gif.unlink(missing_ok=True)
        has_gif = False

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")   # corrupt records are listed from scan_runs
        table = load_run_table(root, on_error="skip")
    result.sweep = analyse_sweep(table) if len(table) else None
    sweep_figs = _sweep_figures(result.sweep, df, fig_dir, sweep_formats)
    result.sweep_figures = [f["id"] for f in sweep_figs]
    for stale in fig_dir.glob("sweep_*.*"):   # a sweep figure of an earlier render that is not made now
        if stale.stem not in result.sweep_figures:
            stale.unlink()
    write_text_atomic(out / "sweep.json", json.dumps(_jsonable(_sweep_json(result.sweep)), indent=2,
                                                     ensure_ascii=False) + "\n")

    result.claims = _jsonable(compute_claims(df, extras))
    write_text_atomic(out / "claims.json", json.dumps(result.claims, indent=2, ensure_ascii=False) + "\n")

    try:
        mc = monte_carlo_table(df)
    except NotInDataset as exc:
        mc = None
        mc_missing = str(exc)
    config_dir = out / "configs"
    written = set()
    for r in runs:
        if r["config"]:
            write_text_atomic(config_dir / _config_name(r["run"]), r["config"])
            written.add(_config_name(r["run"]))
    for stale in config_dir.glob("*.yaml") if config_dir.is_dir() else []:
        if stale.name not in written:   # a run of an earlier render that is gone
            stale.unlink()

    ctx = dict(root=root, generated=generated, runs=runs, counts=counts, extras=extras,
               extra_problems=extra_problems, result=result, captions=captions, has_gif=has_gif, mc=mc,
               mc_missing=None if mc is not None else mc_missing, fig_dir=fig_dir,
               report_prov=_report_provenance(), sweep_figs=sweep_figs, sweep_formats=sweep_formats,
               messages=grouped_messages(pd.DataFrame(runs, columns=["run", "status", "message"])))
    write_text_atomic(out / "index.html", _html(ctx))
    write_text_atomic(out / "report.md", _markdown(ctx))
    result.generated = generated
    return result


def _report_provenance():
    from freeflyer.results.writer import provenance

    prov = provenance()
    try:
        versions = json.loads(prov["package_versions"])
    except ValueError:
        versions = {}
    try:
        from importlib import metadata

        versions["matplotlib"] = metadata.version("matplotlib")
    except Exception:  # noqa: BLE001
        pass
    return prov["git_commit"], versions


def _summary_lines(ctx):
    runs = ctx["runs"]
    by_status = {}
    for r in runs:
        by_status[r["status"]] = by_status.get(r["status"], 0) + 1
    commits = sorted({r["git_commit"] for r in runs if r["git_commit"]})
    report_commit, _ = ctx["report_prov"]
    return [f"Results: {ctx['root']}",
            f"Generated: {ctx['generated']} (report code at git commit {report_commit})",
            f"Runs: {len(runs)} (" + ", ".join(f"{n} {s}" for s, n in sorted(by_status.items())) + ")",
            "Runs' git commits: " + (", ".join(commits) if commits else "—")]


def _missing_items(ctx):
    """Figures (and the GIF) not made, the self-check file if missing, unjudged claims."""
    items = [f"{k}: {v}" for k, v in ctx["result"].missing.items()]
    if "selfcheck" in ctx["extra_problems"]:
        items.append(ctx["extra_problems"]["selfcheck"])
    unjudged = [c["id"] for c in ctx["result"].claims if c["holds"] is None]
    if unjudged:
        items.append(f"{len(unjudged)} claim(s) not judged (their runs are missing; see the claims table): "
                     + ", ".join(unjudged))
    return items


def _version_sets(runs):
    sets = {}
    for r in runs:
        if r["package_versions"]:
            key = json.dumps(r["package_versions"], sort_keys=True)
            sets.setdefault(key, []).append(r["run"])
    return sets


def _img(ctx, fig_id: str) -> str:
    png = (ctx["fig_dir"] / f"{fig_id}.png").read_bytes()
    return f"<img alt='{html.escape(fig_id)}' src='data:image/png;base64,{base64.b64encode(png).decode()}'>"


def _scroll(table_html: str) -> str:
    """A table in a box that scrolls sideways on a narrow screen instead of cutting columns off."""
    return f"<div class='scroll'>{table_html}</div>"


def _toc(ctx) -> list[tuple[str, str, int]]:
    """(anchor, title, level) of the page's sections."""
    res = ctx["result"]
    items = [("sweep", "Your sweep", 1), ("status", "Runs by status", 2)]
    if res.sweep is not None:
        items += [("swept", "Swept parameters and groups", 2)]
        if any(f["kind"] == "metric" for f in ctx["sweep_figs"]):
            items.append(("metrics", "Metrics against the swept parameters", 2))
        if any(f["kind"] == "runs" for f in ctx["sweep_figs"]):
            items.append(("timeseries", "Representative runs", 2))
    items += [("claims", "Papers' claims", 1), ("figures", "Papers' figures", 1),
              ("montecarlo", "Monte-Carlo uncertainty study", 1), ("table1", "P&M Table I, measured", 1),
              ("selfcheck", "Dynamics self-check", 1), ("missing", "Not in this dataset", 1), ("runs", "Runs", 1),
              ("provenance", "Provenance", 1)]
    return items


def _claim_figures(ctx) -> dict[str, list[str]]:
    """claim id -> the ids of the figures made that show it."""
    made = set(ctx["result"].figures)
    out = {}
    for spec in FIGURES:
        for cid in spec.shows:
            if spec.id in made:
                out.setdefault(cid, []).append(spec.id)
    return out


def _html_sweep(ctx) -> list[str]:
    e = html.escape
    res = ctx["result"]
    parts = ["<h2 id='sweep'>Your sweep</h2>", "<h3 id='status'>Runs by status</h3>"]
    counts = [(s_, n, meaning) for s_, n, meaning in _status_rows(ctx)]
    parts.append(_scroll(_html_table(["status", "runs", "meaning"], [[a, str(b), c] for a, b, c in counts])))
    groups = ctx["messages"]
    if groups:
        parts.append("<p>Why runs did not end ok, runs whose messages differ only in their numbers grouped:</p>")
        rows = [[g["status"], str(len(g["runs"])), g["example"],
                 ", ".join(g["runs"][:6]) + (" …" if len(g["runs"]) > 6 else "")] for g in groups]
        parts.append(_scroll(_html_table(["status", "runs", "message (first run's)", "run ids"], rows, "messages")))
    sweep = res.sweep
    if sweep is None:
        parts.append("<p class='missing'>No run records in this folder.</p>")
        return parts
    parts.append("<h3 id='swept'>Swept parameters and groups</h3>")
    if sweep.axes or sweep.replications:
        parts.append("<p>Parameter columns of the run table with more than one value; a seed is a replication "
                     "(each group's spread is over it); a column that is a function of a swept one follows it.</p>")
        parts.append(_scroll(_html_table(_SWEPT_HEAD, _swept_rows(ctx))))
    else:
        parts.append("<p>Every parameter has the same value in every run: one group.</p>")
    head, rows = _group_rows(ctx)
    body = []
    for cells, rep, fig, status in rows:
        link = (f"<a href='#{fig}'>{e(rep)}</a>" if fig else e(rep or "—")) + ("" if status in (None, "ok")
                                                                               else f" ({e(status)})")
        body.append("<tr>" + "".join(f"<td>{e(str(c))}</td>" for c in cells) + f"<td>{link}</td></tr>")
    parts.append(_scroll("<table class='groups'><thead><tr>" + "".join(f"<th>{e(h)}</th>" for h in head) +
                         "</tr></thead><tbody>" + "\n".join(body) + "</tbody></table>"))
    metric_figs = [f for f in ctx["sweep_figs"] if f["kind"] == "metric"]
    if metric_figs:
        parts.append("<h3 id='metrics'>Metrics against the swept parameters</h3>")
        parts.append("<p>" + " · ".join(f"<a href='#{f['id']}'>{e(f['id'][len('sweep_'):])}</a>"
                                        for f in metric_figs) + "</p>")
    run_figs = [f for f in ctx["sweep_figs"] if f["kind"] == "runs"]

    def figure(f):
        files = ", ".join(f"<a href='figures/{f['id']}.{fmt}'>{fmt.upper()}</a>" for fmt in ctx["sweep_formats"])
        return (f"<figure id='{f['id']}'>{_img(ctx, f['id'])}<figcaption>{e(f['caption'])} [{files}]"
                "</figcaption></figure>")

    if metric_figs:   # side by side where the screen is wide enough
        parts.append("<div class='figgrid'>" + "\n".join(figure(f) for f in metric_figs) + "</div>")
    if run_figs:
        parts.append("<h3 id='timeseries'>Representative runs</h3>")
        parts += [figure(f) for f in run_figs]
    return parts


def _breakable(text: str) -> str:
    """Escaped ``text`` that a narrow column may wrap after its underscores (claim ids are long)."""
    return html.escape(text).replace("_", "_<wbr>")


def _measured_html(m) -> str:
    items = _measured_items(m)
    if not items:
        return "—"
    e = html.escape
    return "<dl class='measured'>" + "".join(f"<dt>{e(k)}</dt><dd>{e(v)}</dd>" for k, v in items) + "</dl>"


def _html(ctx) -> str:
    e = html.escape
    res = ctx["result"]
    parts = ["<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>",
             "<meta name='viewport' content='width=device-width, initial-scale=1'>",
             f"<title>freeflyer report — {e(ctx['root'].name)}</title>",
             f"<style>{_CSS}</style></head><body>",
             f"<h1>freeflyer report — {e(ctx['root'].name)}</h1><ul>"]
    parts += [f"<li>{e(s)}</li>" for s in _summary_lines(ctx)] + ["</ul>"]
    toc = _toc(ctx)
    nav = ["<nav class='toc'><b>Contents</b><ul>"]
    for k, (anchor, title, level) in enumerate(toc):
        nxt = toc[k + 1][2] if k + 1 < len(toc) else 1
        nav.append(f"<li><a href='#{anchor}'>{e(title)}</a>" + ("<ul>" if nxt > level else "</li>"))
        if nxt < level:
            nav.append("</ul></li>")
    nav.append("</ul></nav>")
    parts.append("".join(nav))

    parts += _html_sweep(ctx)

    parts.append("<h2 id='claims'>Papers' claims</h2>")
    parts.append("<p>Papadopoulos &amp; Moosavian (P&amp;M), <i>Dynamics &amp; Control of Space Free-Flyers with "
                 "Multiple Manipulators</i>; Umetani &amp; Yoshida (U&amp;Y), <i>Resolved Motion Rate Control of Space "
                 "Manipulators with Generalized Jacobian Matrix</i>: each claim measured on the runs of this folder "
                 "that it needs.</p>")
    held = sum(1 for c in res.claims if c["holds"])
    judged = sum(1 for c in res.claims if c["holds"] is not None)
    parts.append(f"<p>{held} of {judged} judged claims hold ({len(res.claims) - judged} not in this dataset). "
                 "Each verdict follows the rule in its note; <code>claims.json</code> has the numbers.</p>")
    figs_of = _claim_figures(ctx)
    judged_rows = [(c, row) for c, row in zip(res.claims, _claims_rows(res.claims)) if c["holds"] is not None]
    if judged_rows:
        tbl = ["<table class='claims'><thead><tr>" + "".join(f"<th>{e(h)}</th>" for h in _CLAIM_HEAD_HTML) +
               "</tr></thead><tbody>"]
        for c, row in judged_rows:
            cls = "holds" if c["holds"] else "fails"
            figs = " ".join(f"<a href='#{f}'>{e(f)}</a>" for f in figs_of.get(c["id"], [])) or "—"
            # the verdict next to the id, so that a narrow screen shows it without scrolling
            cells = [_breakable(row[0]), e(row[5]), e(row[2]), _measured_html(c["measured"]), figs, e(row[1]), e(row[3]),
                     e(row[6])]
            tbl.append(f"<tr id='claim-{e(c['id'])}'>" + "".join(
                f"<td class='{cls if i == 1 else ''}'>{x}</td>" for i, x in enumerate(cells)) + "</tr>")
        tbl.append("</tbody></table>")
        parts.append(_scroll("\n".join(tbl)))
    unjudged = [c for c in res.claims if c["holds"] is None]
    if unjudged:
        parts.append("<p>Not judged: the runs these claims need are not in this folder (each one's rule is in "
                     "<code>claims.json</code>).</p>")
        rows = []
        for c in unjudged:
            why = c["note"].split(" Not in this dataset: ", 1)[-1].rstrip(".")
            rows.append(f"<tr id='claim-{e(c['id'])}'><td>{_breakable(c['id'])}</td><td>{e(c['paper'])}</td>"
                        f"<td>{e(c['claim'])}</td><td class='missing'>{e(why)}</td></tr>")
        parts.append(_scroll("<table class='claims unjudged'><thead><tr><th>id</th><th>paper</th><th>claim</th>"
                             "<th>not in this dataset</th></tr></thead><tbody>" + "\n".join(rows) + "</tbody></table>"))

    parts.append("<h2 id='figures'>Papers' figures</h2>")
    made = [spec for spec in FIGURES if spec.id not in res.missing]
    if not made:
        parts.append("<p class='missing'>None of the papers' figures has its runs in this folder (each one's reason: "
                     "<a href='#missing'>Not in this dataset</a>).</p>")
    for spec in FIGURES:
        if spec.id in res.missing:
            if made:
                parts.append(f"<p class='missing'><b>{e(spec.id)}</b> ({e(ctx['captions'][spec.id].split(' — ')[0])}): "
                             f"not in this dataset — {e(res.missing[spec.id])}</p>")
            continue
        shows = " ".join(f"<a href='#claim-{e(cid)}'>{e(cid)}</a>" for cid in spec.shows)
        parts.append(f"<figure id='{spec.id}'>{_img(ctx, spec.id)}<figcaption>{e(ctx['captions'][spec.id])} "
                     f"[<a href='figures/{spec.id}.png'>PNG</a>, <a href='figures/{spec.id}.svg'>SVG</a>]"
                     + (f"<br>Claims: {shows}" if shows else "") + "</figcaption></figure>")
        if spec.id == "pm_fig4b" and ctx["has_gif"]:
            gif = (ctx["fig_dir"] / GIF_NAME).read_bytes()
            parts.append(f"<figure id='pm_fig4b_gif'><img alt='P&amp;M Fig. 4(b) animation' "
                         f"src='data:image/gif;base64,{base64.b64encode(gif).decode()}'><figcaption>P&amp;M Fig. 4(b) "
                         f"— animated view of the MB1 capture run [<a href='figures/{GIF_NAME}'>GIF</a>]"
                         "</figcaption></figure>")

    parts.append("<h2 id='montecarlo'>Monte-Carlo uncertainty study</h2>")
    if ctx["mc"] is not None:
        parts.append("<p>pm_capture, nominal planner; median and 95th percentile over the seeds whose run ended "
                     "ok. Effort: ∫ hypot(f_x, f_y) dt. Joint-torque peak: max |u| over all joints.</p>")
        parts.append(_scroll(_html_table(_MC_HEAD, _mc_rows(ctx["mc"]))))
    else:
        parts.append(f"<p class='missing'>Not in this dataset: {e(ctx['mc_missing'])}</p>")

    parts.append("<h2 id='table1'>P&amp;M Table I, measured</h2>")
    if ctx["extras"].get("table1"):
        parts.append(_scroll(_html_table(_T1_HEAD, _table1_rows(ctx["extras"]["table1"]))))
    else:
        parts.append(f"<p class='missing'>{e(ctx['extra_problems'].get('table1', ''))}</p>")

    parts.append("<h2 id='selfcheck'>Dynamics self-check</h2>")
    sc = ctx["extras"].get("selfcheck")
    if sc is not None:
        rows = _selfcheck_rows(sc) if isinstance(sc, dict) else None
        parts.append(_scroll(_html_table(_SC_HEAD, rows)) if rows else f"<pre>{e(json.dumps(sc, indent=2))}</pre>")
    else:
        parts.append(f"<p class='missing'>{e(ctx['extra_problems'].get('selfcheck', ''))}</p>")

    missing = _missing_items(ctx)
    parts.append("<h2 id='missing'>Not in this dataset</h2>")
    parts.append("<ul class='missing'>" + "".join(f"<li>{e(m)}</li>" for m in missing) + "</ul>" if missing
                 else "<p>Every figure, table and claim could be computed.</p>")

    parts.append("<h2 id='runs'>Runs</h2>")
    bad = [r for r in ctx["runs"] if r["status"] != "ok"]
    if bad:
        parts.append("<p><b>Runs that did not end ok:</b></p><ul>" + "".join(
            f"<li class='fails'>{e(r['run'])}: {e(r['status'])} — {e(r['message'] or '')}</li>" for r in bad) + "</ul>")
    parts.append(_scroll(_html_table(_RUN_HEAD, _run_rows(ctx["runs"], ctx["counts"]))))

    parts.append("<h2 id='provenance'>Provenance</h2>")
    commit, versions = ctx["report_prov"]
    parts.append(f"<p>Report generated {e(ctx['generated'])} by freeflyer at git commit {e(commit)}; "
                 "package versions: " + e(", ".join(f"{k} {v}" for k, v in versions.items())) + ".</p>")
    for key, names in _version_sets(ctx["runs"]).items():
        vs = json.loads(key)
        parts.append(f"<p>Package versions of {len(names)} run(s): " +
                     e(", ".join(f"{k} {v}" for k, v in vs.items())) + "</p>")
    for r in ctx["runs"]:
        head = f"{r['run']} — {r['status']}, git {r['git_commit'] or '—'}, written {r['date'] or '—'}"
        body = (f"<pre>{e(r['config'])}</pre><p><a href='configs/{quote(_config_name(r['run']), safe='=')}'>config file</a></p>"
                if r["config"] else f"<p>{e(r['message'])}</p>")
        parts.append(f"<details><summary>{e(head)}</summary>{body}</details>")
    parts.append("</body></html>")
    return "\n".join(parts)


def _status_rows(ctx):
    """(status, runs, meaning) of every run of the folder, incomplete and corrupt ones included."""
    from freeflyer.results import records

    counts = {}
    for r in ctx["runs"]:
        counts[r["status"]] = counts.get(r["status"], 0) + 1
    extra = {"incomplete": "samples without a run record (interrupted or still running)",
             "corrupt": "a run record that cannot be read"}
    order = [s_ for s_ in records.STATUSES if s_ in counts] + sorted(s_ for s_ in counts if s_ not in records.STATUSES)
    return [(s_, counts[s_], records.STATUSES.get(s_, (extra.get(s_, "unknown status"),))[0]) for s_ in order]


def _markdown(ctx) -> str:
    res = ctx["result"]
    md = ["# freeflyer — reproduction report", "",
          "Papadopoulos & Moosavian (P&M), *Dynamics & Control of Space Free-Flyers with Multiple Manipulators*; "
          "Umetani & Yoshida (U&Y), *Resolved Motion Rate Control of Space Manipulators with Generalized Jacobian "
          "Matrix*.", ""]
    md += [f"- {s}" for s in _summary_lines(ctx)] + ["", "## Not in this dataset", ""]
    missing = _missing_items(ctx)
    md += [f"- {m}" for m in missing] if missing else ["Every figure, table and claim could be computed."]
    held = sum(1 for c in res.claims if c["holds"])
    judged = sum(1 for c in res.claims if c["holds"] is not None)
    md += ["", "## Claims", "", f"{held} of {judged} judged claims hold ({len(res.claims) - judged} not in this "
           "dataset); numbers in `claims.json`.", "", _md_table(_CLAIM_HEAD, _claims_rows(res.claims)), "",
           "## Figures", ""]
    for spec in FIGURES:
        cap = ctx["captions"][spec.id]
        if spec.id in res.missing:
            md += [f"- **{spec.id}** ({cap.split(' — ')[0]}): not in this dataset — {res.missing[spec.id]}", ""]
            continue
        md += [f"![{spec.id}](figures/{spec.id}.png)", "", f"*{cap}* ([SVG](figures/{spec.id}.svg))", ""]
        if spec.id == "pm_fig4b" and ctx["has_gif"]:
            md += [f"![P&M Fig. 4(b) animation](figures/{GIF_NAME})", "",
                   "*P&M Fig. 4(b) — animated view of the MB1 capture run.*", ""]
    md += ["## Monte-Carlo uncertainty study", ""]
    md += ([_md_table(_MC_HEAD, _mc_rows(ctx["mc"]))] if ctx["mc"] is not None
           else [f"Not in this dataset: {ctx['mc_missing']}"])
    md += ["", "## P&M Table I, measured", ""]
    md += ([_md_table(_T1_HEAD, _table1_rows(ctx["extras"]["table1"]))] if ctx["extras"].get("table1")
           else [ctx["extra_problems"].get("table1", "")])
    md += ["", "## Dynamics self-check", ""]
    sc = ctx["extras"].get("selfcheck")
    if sc is not None:
        rows = _selfcheck_rows(sc) if isinstance(sc, dict) else None
        md += [_md_table(_SC_HEAD, rows)] if rows else ["```json", json.dumps(sc, indent=2), "```"]
    else:
        md += [ctx["extra_problems"].get("selfcheck", "")]
    md += ["", "## Runs", ""]
    bad = [r for r in ctx["runs"] if r["status"] != "ok"]
    if bad:
        md += ["Runs that did not end ok:", ""] + [f"- `{r['run']}`: {r['status']} — {r['message']}" for r in bad] + [""]
    md += [_md_table(_RUN_HEAD, _run_rows(ctx["runs"], ctx["counts"])), "", "## Provenance", ""]
    commit, versions = ctx["report_prov"]
    md += [f"Report generated {ctx['generated']} by freeflyer at git commit {commit}; package versions: "
           + ", ".join(f"{k} {v}" for k, v in versions.items()) + ".", ""]
    for key, names in _version_sets(ctx["runs"]).items():
        md += [f"Package versions of {len(names)} run(s): " + ", ".join(f"{k} {v}" for k, v in json.loads(key).items()),
               ""]
    for r in ctx["runs"]:
        link = f"[config](configs/{quote(_config_name(r['run']), safe='=')})" if r["config"] else r["message"]
        md.append(f"- `{r['run']}` — {r['status']}, git {r['git_commit'] or '—'}, written {r['date'] or '—'}: {link}")
    return "\n".join(md) + "\n"

