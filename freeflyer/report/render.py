"""The generated report: ``render_report(results_dir, out_dir)`` writes

* ``out_dir/index.html`` — self-contained (figures embedded as base64; PNG/SVG/GIF also beside it),
* ``out_dir/report.md`` — the same content in Markdown, figures linked,
* ``out_dir/claims.json`` — the claims list (:func:`freeflyer.report.claims`),
* ``out_dir/figures/<id>.png|svg`` and ``figures/pm_fig4b.gif``,
* ``out_dir/configs/<run>.yaml`` — each run's resolved config.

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
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from urllib.parse import quote

import numpy as np

from freeflyer.results.dataset import find_runs, load_results
from .animation import animate_pm4b
from .claims import claims as compute_claims
from .data import NotInDataset, load_extras, monte_carlo_table
from .figures import FIGURES, save_figure
from .io import write_text_atomic

__all__ = ["render_report", "RenderResult", "scan_runs"]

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


def _fmt_measured(m) -> list[str]:
    if not m:
        return []
    return [f"{k} = {_fmt(v)}" for k, v in m.items()]


def _verdict(h) -> str:
    return "—" if h is None else ("holds" if h else "does not hold")


# ------------------------------------------------------------------------- tables (rows of strings)
def _claims_rows(cl):
    return [[c["id"], c["paper"], c["claim"], c["paper_value"] or "—", "; ".join(_fmt_measured(c["measured"])) or "—",
             _verdict(c["holds"]), c["note"] + (f" {'Why it does not hold' if c['holds'] is False else 'Note'}: "
                                                  f"{c['explanation']}" if c["explanation"] else "")]
            for c in cl]


_CLAIM_HEAD = ["id", "paper", "claim", "paper's words", "measured", "verdict", "rule / note"]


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
        rows.append([r["family"], str(N), str(r["table_tj_mul"]), str(r["law_tj_mul"]), str(r["step_tj_mul"]),
                     str(r["table_mb1_mul"]), str(r["law_mb1_mul"]), str(r["step_mb1_mul"]),
                     _fmt(r["step_mb1_mul"] / r["step_tj_mul"]),
                     _fmt(w["tj_us"]) if w else "—", _fmt(w["mb1_us"]) if w else "—"])
    return rows


_T1_HEAD = ["family", "N", "TJ mults, Table I 3N²", "TJ law (counted)", "TJ whole step (counted)",
            "MB1 mults, Table I 2N³+7N²", "MB1 law (counted)", "MB1 whole step (counted)", "whole step MB1/TJ",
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


_CSS = """body{font-family:sans-serif;max-width:1200px;margin:2em auto;padding:0 1em;color:#222}
table{border-collapse:collapse;margin:1em 0;font-size:0.85em}th,td{border:1px solid #ccc;padding:3px 6px;
vertical-align:top;text-align:left}th{background:#f0f0f0}figure{margin:2em 0}img{max-width:100%}
figcaption{font-size:0.9em;color:#333}.holds{color:#060}.fails{color:#a00}pre{background:#f7f7f7;padding:0.5em;
overflow-x:auto;font-size:0.8em}.missing{color:#a60}"""


def render_report(results_dir, out_dir, *, gif_frames: int = 48, formats=("png", "svg")) -> RenderResult:
    """Render the report of the runs under ``results_dir`` into ``out_dir`` (see module doc).

    Works on partial datasets: figures and claims whose runs are missing are listed as
    "not in this dataset"; incomplete or corrupt run directories are listed, not read.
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
        df = load_results(root, on_error="skip")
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
               report_prov=_report_provenance())
    write_text_atomic(out / "index.html", _html(ctx))
    write_text_atomic(out / "report.md", _markdown(ctx))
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


def _html(ctx) -> str:
    e = html.escape
    res = ctx["result"]
    parts = ["<!DOCTYPE html><html><head><meta charset='utf-8'><title>freeflyer — paper report</title>",
             f"<style>{_CSS}</style></head><body>",
             "<h1>freeflyer — reproduction report</h1>",
             "<p>Papadopoulos &amp; Moosavian (P&amp;M), <i>Dynamics &amp; Control of Space Free-Flyers with Multiple "
             "Manipulators</i>; Umetani &amp; Yoshida (U&amp;Y), <i>Resolved Motion Rate Control of Space "
             "Manipulators with Generalized Jacobian Matrix</i>.</p><ul>"]
    parts += [f"<li>{e(s)}</li>" for s in _summary_lines(ctx)] + ["</ul>"]
    missing = _missing_items(ctx)
    parts.append("<h2 id='missing'>Not in this dataset</h2>")
    parts.append("<ul class='missing'>" + "".join(f"<li>{e(m)}</li>" for m in missing) + "</ul>" if missing
                 else "<p>Every figure, table and claim could be computed.</p>")

    parts.append("<h2 id='claims'>Claims</h2>")
    held = sum(1 for c in res.claims if c["holds"])
    judged = sum(1 for c in res.claims if c["holds"] is not None)
    parts.append(f"<p>{held} of {judged} judged claims hold ({len(res.claims) - judged} not in this dataset). "
                 "Each verdict follows the rule in its note; <code>claims.json</code> has the numbers.</p>")
    rows = _claims_rows(res.claims)
    tbl = [f'<table class="claims"><thead><tr>' + "".join(f"<th>{e(h)}</th>" for h in _CLAIM_HEAD) +
           "</tr></thead><tbody>"]
    for c, row in zip(res.claims, rows):
        cls = "" if c["holds"] is None else ("holds" if c["holds"] else "fails")
        tbl.append("<tr>" + "".join(f"<td class='{cls if i == 5 else ''}'>{e(str(x))}</td>"
                                    for i, x in enumerate(row)) + "</tr>")
    tbl.append("</tbody></table>")
    parts.append("\n".join(tbl))

    parts.append("<h2 id='figures'>Figures</h2>")
    for spec in FIGURES:
        if spec.id in res.missing:
            parts.append(f"<p class='missing'><b>{e(spec.id)}</b> ({e(ctx['captions'][spec.id].split(' — ')[0])}): "
                         f"not in this dataset — {e(res.missing[spec.id])}</p>")
            continue
        png = (ctx["fig_dir"] / f"{spec.id}.png").read_bytes()
        parts.append(f"<figure id='{spec.id}'><img alt='{e(spec.id)}' src='data:image/png;base64,"
                     f"{base64.b64encode(png).decode()}'><figcaption>{e(ctx['captions'][spec.id])} "
                     f"[<a href='figures/{spec.id}.png'>PNG</a>, <a href='figures/{spec.id}.svg'>SVG</a>]"
                     "</figcaption></figure>")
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
        parts.append(_html_table(_MC_HEAD, _mc_rows(ctx["mc"])))
    else:
        parts.append(f"<p class='missing'>Not in this dataset: {e(ctx['mc_missing'])}</p>")

    parts.append("<h2 id='table1'>P&amp;M Table I, measured</h2>")
    if ctx["extras"].get("table1"):
        parts.append(_html_table(_T1_HEAD, _table1_rows(ctx["extras"]["table1"])))
    else:
        parts.append(f"<p class='missing'>{e(ctx['extra_problems'].get('table1', ''))}</p>")

    parts.append("<h2 id='selfcheck'>Dynamics self-check</h2>")
    sc = ctx["extras"].get("selfcheck")
    if sc is not None:
        rows = _selfcheck_rows(sc) if isinstance(sc, dict) else None
        parts.append(_html_table(_SC_HEAD, rows) if rows else f"<pre>{e(json.dumps(sc, indent=2))}</pre>")
    else:
        parts.append(f"<p class='missing'>{e(ctx['extra_problems'].get('selfcheck', ''))}</p>")

    parts.append("<h2 id='runs'>Runs</h2>")
    bad = [r for r in ctx["runs"] if r["status"] != "ok"]
    if bad:
        parts.append("<p><b>Runs that did not end ok:</b></p><ul>" + "".join(
            f"<li class='fails'>{e(r['run'])}: {e(r['status'])} — {e(r['message'] or '')}</li>" for r in bad) + "</ul>")
    parts.append(_html_table(_RUN_HEAD, _run_rows(ctx["runs"], ctx["counts"])))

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

