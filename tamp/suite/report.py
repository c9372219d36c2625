"""The report of a results file: a markdown page (and the same as HTML) with per-planner
coverage, coverage by family, a per-problem table and the figures of :mod:`figures`.

Definitions used in the tables:

- *solved*: the planner returned a plan (status ``solved`` or ``invalid-plan``);
  *valid*: the validator accepted it (status ``solved``); *valid in motion*: it also
  accepted it with states inside every set's motion checked (``Row.motion_valid``);
- *expected-feasible solved*: valid plans on problems whose metadata says ``expected:
  feasible``, over how many such problems the planner ran;
- *infeasible proven*: problems whose metadata says ``expected: infeasible`` on which the
  planner returned no plan (``infeasible`` or ``no-plan``), over how many it ran. A plan
  there would be a validator-accepted counterexample to the label, so it is listed apart.
"""

from __future__ import annotations

import html
import statistics
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from domain.atomic import write_bytes_atomic, write_text_atomic
from tamp.suite import figures
from tamp.suite.results import Results
from tamp.suite.rows import Row, RowStatus

Block = tuple[Any, ...]
"""One block of the page: ("h2", text), ("p", text), ("table", header, rows) or
("img", file name, alt text)."""


@dataclass(frozen=True, slots=True)
class Coverage:
    """One planner's line of the coverage table (counts of its rows)."""

    planner: str
    tasks: int
    solved: int
    valid: int
    motion_valid: int
    feasible_solved: int
    feasible: int
    infeasible_proven: int
    infeasible: int
    by_status: dict[str, int]
    median_time_s: float | None


def coverage(rows: Sequence[Row], planner: str) -> Coverage:
    """The coverage of ``planner`` over its rows (see the module docstring)."""
    mine = [r for r in rows if r.planner == planner]
    feasible = [r for r in mine if r.expected == "feasible"]
    infeasible = [r for r in mine if r.expected == "infeasible"]
    no_plan = (RowStatus.NO_PLAN, RowStatus.INFEASIBLE)
    times = [r.time_s for r in mine if figures.solved(r)]
    return Coverage(
        planner=planner,
        tasks=len(mine),
        solved=sum(r.success for r in mine),
        valid=sum(figures.solved(r) for r in mine),
        motion_valid=sum(figures.solved(r) and r.motion_valid for r in mine),
        feasible_solved=sum(figures.solved(r) for r in feasible),
        feasible=len(feasible),
        infeasible_proven=sum(r.status in no_plan for r in infeasible),
        infeasible=len(infeasible),
        by_status={s.value: sum(r.status is s for r in mine) for s in RowStatus},
        median_time_s=statistics.median(times) if times else None,
    )


def planners_of(rows: Sequence[Row]) -> list[str]:
    """The planners of ``rows`` in order of first appearance, ``heuristic`` first."""
    names = list(dict.fromkeys(r.planner for r in rows))
    return sorted(names, key=lambda n: (n != "heuristic", names.index(n)))


def report_blocks(results: Results, source: str, fits: dict[str, figures.Fit]) -> list[Block]:
    """The page of ``results`` as blocks (figures referenced by file name)."""
    rows = list(results.latest())
    planners = planners_of(rows)
    head = results.header
    first_of: dict[str, Row] = {}
    for row in rows:
        first_of.setdefault(row.file, row)
    problems = list(first_of)
    blocks: list[Block] = [
        ("h1", "Benchmark report"),
        (
            "p",
            f"{len(rows)} runs of {len(planners)} planners ({', '.join(planners)}) on "
            f"{len(problems)} problems, from `{source}` (suites: "
            f"{_listed(head.get('suites'))}; time limit "
            f"{head.get('time_limit_s', '?')} s per run; seed {head.get('seed', '?')}; "
            f"executor {head.get('executor', '?')} with {head.get('jobs', '?')} jobs).",
        ),
        ("h2", "Coverage per planner"),
    ]
    header = ["planner", "runs", "solved", "valid", "valid in motion", "expected-feasible solved"]
    header += ["infeasible proven", "no-plan", "timeout", "invalid-plan", "out-of-memory"]
    header += ["error"]
    header += ["median time of valid [s]"]
    simulated = any(r.sim_valid is not None for r in rows)
    if simulated:
        header.append("valid in MuJoCo / simulated")
    table = []
    for name in planners:
        c = coverage(rows, name)
        table.append(
            [
                name,
                c.tasks,
                c.solved,
                c.valid,
                c.motion_valid,
                f"{c.feasible_solved}/{c.feasible}" if c.feasible else "-",
                f"{c.infeasible_proven}/{c.infeasible}" if c.infeasible else "-",
                c.by_status["no-plan"],
                c.by_status["timeout"],
                c.by_status["invalid-plan"],
                c.by_status["out-of-memory"],
                c.by_status["error"],
                "-" if c.median_time_s is None else f"{c.median_time_s:.2f}",
            ]
            + ([_sim_cell(rows, name)] if simulated else [])
        )
    blocks.append(("table", header, table))
    blocks += _family_blocks(rows, planners)
    blocks += [
        ("h2", "Time against problem size"),
        ("img", "time_vs_size.png", "planning time against cables and interlinks, log-log"),
        (
            "p",
            _fit_text(fits) if any(map(figures.solved, rows)) else f"{NO_PLANS}: nothing to draw.",
        ),
        ("h2", "Plan quality against the heuristic planner"),
        ("img", "plan_quality.png", "action sets and actions against the heuristic planner"),
        *_quality_note(rows, planners),
        ("h2", "Shape solves and oracle calls"),
        ("img", "effort.png", "shape solves and oracle calls per task"),
    ]
    if any(r.robust_share is not None for r in rows):
        blocks += [
            ("h2", "Robustness (bench --robust)"),
            ("img", "worst_slack.png", "worst interlink slack over each plan's ensemble"),
        ]
    blocks += [
        ("h2", "Per problem"),
    ]
    per_header = ["problem", "family", "expected", "cables", "interlinks"]
    per_header += [f"{p}: status, sets/actions, time [s]" for p in planners]
    by_key = {(r.file, r.planner): r for r in rows}
    per_rows = []
    for file in problems:
        first = first_of[file]
        line: list[Any] = [first.problem, first.family or "-", first.expected or "-"]
        line += [first.cables, first.interlinks]
        for p in planners:
            r = by_key.get((file, p))
            line.append("-" if r is None else _cell(r))
        per_rows.append(line)
    blocks.append(("table", per_header, per_rows))
    return blocks


NO_PLANS = figures.NOTHING.capitalize()


def _sim_cell(rows: Sequence[Row], planner: str) -> str:
    """``bench --simulate``: plans of ``planner`` valid in MuJoCo / plans simulated."""
    sims = [r.sim_valid for r in rows if r.planner == planner and r.sim_valid is not None]
    return f"{sum(sims)}/{len(sims)}" if sims else "-"


def _quality_note(rows: Sequence[Row], planners: Sequence[str]) -> list[Block]:
    """A line when no problem has valid plans of the first planner and another one."""
    base = {r.file for r in rows if r.planner == planners[0] and figures.solved(r)}
    if any(r.planner != planners[0] and figures.solved(r) and r.file in base for r in rows):
        return []
    return [("p", f"{NO_PLANS} of {planners[0]} and another planner on one problem.")]


def _listed(value: Any) -> str:
    """A header value as text: a list joined by commas, anything else as itself, '?' when
    missing or empty (the header is the run's own record; the report does not judge it)."""
    if isinstance(value, list | tuple):
        return ", ".join(map(str, value)) or "?"
    return "?" if value is None or value == "" else str(value)


def _family_blocks(rows: Sequence[Row], planners: Sequence[str]) -> list[Block]:
    families = sorted({r.family for r in rows if r.family})
    if not families:
        return [("p", "The problems carry no family in their metadata.")]
    table = []
    for fam in families:
        line: list[Any] = [fam, len({r.file for r in rows if r.family == fam})]
        for p in planners:
            mine = [r for r in rows if r.family == fam and r.planner == p]
            line.append(f"{sum(figures.solved(r) for r in mine)}/{len(mine)}")
        table.append(line)
    return [
        ("h2", "Coverage by family"),
        ("table", ["family", "problems", *(f"{p} valid" for p in planners)], table),
        ("img", "coverage_by_family.png", "share of valid plans per family and planner"),
    ]


def _cell(r: Row) -> str:
    if r.success:
        return f"{r.status.value}, {r.action_sets}/{r.actions}, {r.time_s:.2f}"
    return f"{r.status.value}, -, {r.time_s:.2f}"


def _fit_text(fits: dict[str, figures.Fit]) -> str:
    if not fits:
        return "Too few distinct sizes among the solved problems to fit a growth exponent."
    parts = [
        f"{key.split('/')[0]} against {key.split('/')[1]}: t ∝ n^{f.exponent:.2f} ({f.points} runs)"
        for key, f in sorted(fits.items())
    ]
    return (
        "Fitted growth exponents (least squares of log t on log n over the valid plans): "
        + "; ".join(parts)
        + "."
    )


def to_markdown(blocks: Sequence[Block]) -> str:
    """The blocks as GitHub-flavoured markdown."""
    out: list[str] = []
    for block in blocks:
        kind = block[0]
        if kind == "h1":
            out.append(f"# {block[1]}")
        elif kind == "h2":
            out.append(f"## {block[1]}")
        elif kind == "p":
            out.append(str(block[1]))
        elif kind == "img":
            out.append(f"![{block[2]}]({block[1]})")
        else:
            header, rows = block[1], block[2]
            lines = ["| " + " | ".join(map(str, header)) + " |"]
            lines.append("|" + "|".join("---" for _ in header) + "|")
            lines += ["| " + " | ".join(_md(c) for c in row) + " |" for row in rows]
            out.append("\n".join(lines))
    return "\n\n".join(out) + "\n"


def _md(cell: Any) -> str:
    return str(cell).replace("|", "\\|")


def to_html(blocks: Sequence[Block], title: str = "Benchmark report") -> str:
    """The blocks as one standalone HTML page."""
    body: list[str] = []
    for block in blocks:
        kind = block[0]
        if kind in ("h1", "h2"):
            body.append(f"<{kind}>{html.escape(str(block[1]))}</{kind}>")
        elif kind == "p":
            body.append(f"<p>{html.escape(str(block[1])).replace('`', '')}</p>")
        elif kind == "img":
            src, alt = html.escape(block[1]), html.escape(block[2])
            body.append(f'<p><img src="{src}" alt="{alt}" style="max-width:100%"></p>')
        else:
            head = "".join(f"<th>{html.escape(str(c))}</th>" for c in block[1])
            rows = "".join(
                "<tr>" + "".join(f"<td>{html.escape(str(c))}</td>" for c in row) + "</tr>"
                for row in block[2]
            )
            body.append(f"<table><thead><tr>{head}</tr></thead><tbody>{rows}</tbody></table>")
    style = (
        "body{font-family:sans-serif;max-width:70em;margin:2em auto}"
        "table{border-collapse:collapse}td,th{border:1px solid #bbb;padding:2px 6px}"
    )
    return (
        f"<!doctype html>\n<html><head><meta charset='utf-8'><title>{html.escape(title)}"
        f"</title><style>{style}</style></head><body>\n" + "\n".join(body) + "\n</body></html>\n"
    )


def write_report(results: Results, out: Path, source: str = "") -> list[Path]:
    """Write ``out``/report.md, report.html and the PNG figures of ``results``.

    Returns the paths written. Raises ValueError when ``results`` holds no row and OSError
    when a file cannot be written (each file is written atomically).
    """
    rows = list(results.latest())
    if not rows:
        raise ValueError("no rows to report")
    planners = planners_of(rows)
    out.mkdir(parents=True, exist_ok=True)
    time_png, fits = figures.time_vs_size(rows, planners)
    pictures = {
        "time_vs_size.png": time_png,
        "plan_quality.png": figures.plan_quality(rows, planners, planners[0]),
        "effort.png": figures.effort(rows, planners),
    }
    if any(r.family for r in rows):
        pictures["coverage_by_family.png"] = figures.coverage_by_family(rows, planners)
    from tamp.suite.robust_figure import has_robust, worst_slack_figure

    if has_robust(rows):
        pictures["worst_slack.png"] = worst_slack_figure(rows, planners)
    written = []
    for name, data in pictures.items():
        write_bytes_atomic(out / name, data)
        written.append(out / name)
    blocks = report_blocks(results, source, fits)
    write_text_atomic(out / "report.md", to_markdown(blocks))
    write_text_atomic(out / "report.html", to_html(blocks))
    return [*written, out / "report.md", out / "report.html"]
