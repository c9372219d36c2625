"""Robustness evidence: are nominal plans robust, does ``--robust`` find robust ones, and
what does robustness cost. Writes ``docs/robustness.md``.

Run: ``.venv/bin/python bench/robust.py timing`` (robust validation of paper_3x2 with its 4
corners + 16 samples against the nominal replay; ``plan --robust`` with tamp on paper_3x2
and on the 20-cable bay of ``bench/limits.py`` against the nominal plan; medians of
``--repeats``), ``.venv/bin/python bench/robust.py sweep`` (every shipped problem and the
smoke, needs-two and families suites, planned with heuristic, tamp and tamp --optimize;
each valid plan validated on the ensemble of EI ± 10 % / ± 20 % with w ± 5 %; where it is
not robust, ``--robust`` with the same planner), then ``.venv/bin/python bench/robust.py
write``. Rows stream to ``out/robust/*.jsonl`` and a restarted sweep skips the rows it has.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import logging
import statistics
import sys
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path
from typing import Any

from robust_doc import DOC_HEAD, DOC_TAIL, SWEEP_TEXT, TIMING_TEXT

ROOT = Path(__file__).resolve().parents[1]
OUT = ROOT / "out" / "robust"
SUITES = ("smoke", "needs-two", "families")
PLANNERS = ("heuristic", "tamp", "tamp --optimize")
LEVELS = {"EI ±10 %, w ±5 %": (0.10, 0.05), "EI ±20 %, w ±5 %": (0.20, 0.05)}


def _uncertainty(ei: float, w: float) -> Any:
    from domain.model import CableUncertainty, Uncertainty

    return Uncertainty(cables=CableUncertainty(bending_stiffness=ei, weight=w))


def problem_files() -> list[tuple[str, Path]]:
    """(suite, file) of every shipped problem and suite problem, each distinct file once."""
    seen: set[str] = set()
    out = []
    groups = [("shipped", sorted(ROOT.glob("problems/*.yaml")))]
    groups += [(s, sorted((ROOT / "problems/suites" / s).glob("*.yaml"))) for s in SUITES]
    for suite, files in groups:
        for f in files:
            if f.name == "index.yaml":
                continue
            digest = hashlib.sha256(f.read_bytes()).hexdigest()
            if digest not in seen:
                seen.add(digest)
                out.append((suite, f))
    return out


def sweep_job(job: tuple[str, str, str, float, float, int]) -> dict[str, Any]:
    """Plan one problem with one planner, validate the plan on both ensembles, and plan
    robustly where it is not robust. Never raises: errors are in the row."""
    suite, file, planner, limit, robust_limit, members = job
    logging.basicConfig(level=logging.ERROR)
    from domain import InputError, load_problem, validate_plan
    from tamp.planner import PlannerConfig, plan
    from tamp.robust import robust_validate
    from tamp.robust.plan import plan_robust

    row: dict[str, Any] = {"suite": suite, "file": file, "planner": planner}
    try:
        problem = load_problem(ROOT / file)
    except InputError as exc:
        row.update(status="bad-input", reason=str(exc)[:200])
        return row
    name = planner.split()[0]
    optimize = planner.endswith("--optimize")
    t0 = time.perf_counter()
    result = plan(problem, name, PlannerConfig(time_limit_s=limit, optimize=optimize))
    row.update(
        problem=problem.name,
        status=result.status.value,
        plan_s=round(time.perf_counter() - t0, 3),
        sets=len(result.plan.action_sets) if result.plan else 0,
    )
    if result.plan is None or not validate_plan(problem, result.plan).valid:
        row["valid"] = False
        return row
    row["valid"] = True
    for level, (ei, w) in LEVELS.items():
        u = _uncertainty(ei, w)
        t1 = time.perf_counter()
        rep = robust_validate(problem, result.plan, uncertainty=u, members=members, jobs=1)
        entry: dict[str, Any] = {
            "robust": rep.robust,
            "share": rep.share,
            "worst_slack": rep.worst_slack,
            "validate_s": round(time.perf_counter() - t1, 3),
            "failing": sorted({f.member for f in rep.failures})[:4],
        }
        if not rep.robust and not optimize:
            t2 = time.perf_counter()
            out = plan_robust(
                problem,
                name,
                PlannerConfig(time_limit_s=robust_limit),
                uncertainty=u,
                members=members,
            )
            r = out.result
            entry["robust_plan"] = {
                "status": r.status.value,
                "robust": out.report is not None and out.report.robust,
                "share": None if out.report is None else out.report.share,
                "sets": len(r.plan.action_sets) if r.plan else 0,
                "time_s": round(time.perf_counter() - t2, 3),
                "reason": r.reason[:160],
            }
        row[level] = entry
    return row


def _done(path: Path) -> set[tuple[str, str]]:
    if not path.exists():
        return set()
    return {(r["file"], r["planner"]) for r in map(json.loads, path.read_text().splitlines())}


def sweep(args: argparse.Namespace) -> None:
    OUT.mkdir(parents=True, exist_ok=True)
    path = OUT / "sweep.jsonl"
    done = _done(path)
    # heuristic and tamp over every suite first, tamp --optimize (the slowest) last
    jobs = [
        (suite, str(f.relative_to(ROOT)), p, args.time_limit, args.robust_limit, args.members)
        for group in (PLANNERS[:2], PLANNERS[2:])
        for suite, f in problem_files()
        for p in group
        if (str(f.relative_to(ROOT)), p) not in done
    ]
    print(f"{len(jobs)} jobs ({len(done)} done) on {args.jobs} processes", file=sys.stderr)
    with ProcessPoolExecutor(args.jobs) as pool, path.open("a") as sink:
        futures = [pool.submit(sweep_job, j) for j in jobs]
        for k, fut in enumerate(as_completed(futures), 1):
            row = fut.result()
            sink.write(json.dumps(row) + "\n")
            sink.flush()
            print(
                f"[{k}/{len(jobs)}] {row['file']} {row['planner']}: {row.get('status')}",
                file=sys.stderr,
            )


def _median_time(fun: Any, repeats: int) -> tuple[float, Any]:
    times, out = [], None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fun()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), out


def timing(args: argparse.Namespace) -> None:
    sys.path.insert(0, str(ROOT / "bench"))
    from limits import twenty_cables

    from domain import load_plan, load_problem, validate_plan
    from domain.problem_io import problem_from_data
    from tamp.planner import PlannerConfig, plan
    from tamp.robust import robust_validate
    from tamp.robust.plan import plan_robust

    OUT.mkdir(parents=True, exist_ok=True)
    path = OUT / "timing.json"
    rows: dict[str, Any] = json.loads(path.read_text()) if path.exists() else {}
    cases = args.cases.split(",")
    u = _uncertainty(0.2, 0.05)
    paper = load_problem(ROOT / "problems/paper_3x2.yaml")
    paper_plan = load_plan(ROOT / "problems/paper_3x2.plan.json")
    validate_plan(paper, paper_plan)  # warm-up: compiled code loaded, first solves done
    rows["repeats"] = args.repeats
    if "validate" in cases:
        nominal_s, _ = _median_time(lambda: validate_plan(paper, paper_plan), args.repeats)
        rows["nominal_replay_s"] = nominal_s
        for jobs in (1, 2):
            t, rep = _median_time(
                lambda jobs=jobs: robust_validate(
                    paper, paper_plan, uncertainty=u, members=16, jobs=jobs
                ),
                args.repeats,
            )
            rows[f"robust_validate_jobs{jobs}_s"] = t
            rows[f"robust_validate_jobs{jobs}_used"] = rep.stats["jobs"]
            rows["robust_validate_members"] = len(rep.members)
            rows["paper_plan_share"] = rep.share
        print(json.dumps(rows), file=sys.stderr)
    problems = {
        "paper_3x2": paper,
        "bay20": problem_from_data(twenty_cables(), "20-cables"),
    }
    for label in (c for c in cases if c in problems):
        problem = problems[label]
        config = PlannerConfig(time_limit_s=args.time_limit)
        t, res = _median_time(lambda p=problem, c=config: plan(p, "tamp", c), args.repeats)
        rows[f"{label}_plan_s"] = t
        rows[f"{label}_plan_sets"] = len(res.plan.action_sets) if res.plan else None
        t, out = _median_time(
            lambda p=problem, c=config: plan_robust(
                p, "tamp", c, uncertainty=u, members=16, jobs=1
            ),
            args.repeats,
        )
        r = out.result
        rows[f"{label}_robust_plan_s"] = t
        rows[f"{label}_robust_search_s"] = r.stats.get("time_s")
        rows[f"{label}_robust_status"] = r.status.value
        rows[f"{label}_robust_sets"] = len(r.plan.action_sets) if r.plan else None
        rows[f"{label}_robust_share"] = None if out.report is None else out.report.share
        rows[f"{label}_time_limit_s"] = args.time_limit
        print(json.dumps(rows), file=sys.stderr)
    path.write_text(json.dumps(rows, indent=1) + "\n")
    print(json.dumps(rows, indent=1))


def _md_table(header: list[str], rows: list[list[Any]]) -> list[str]:
    out = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    out += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    return out


def _median(values: list[float]) -> str:
    return f"{statistics.median(values):.2f}" if values else "-"


def write(args: argparse.Namespace) -> None:
    path = OUT / "sweep.jsonl"
    rows = [json.loads(x) for x in path.read_text().splitlines()] if path.exists() else []
    timing_rows = (
        json.loads((OUT / "timing.json").read_text()) if (OUT / "timing.json").exists() else {}
    )
    lines = [DOC_HEAD.strip(), ""]
    if timing_rows:
        t = timing_rows
        # the robust run replays the nominal problem too: members + 1 replays
        per_member = t["nominal_replay_s"] * (t["robust_validate_members"] + 1)
        lines += ["## What robustness costs", "", TIMING_TEXT.format(**t).strip(), ""]
        lines += _md_table(
            ["run", "nominal [s]", "robust [s]", "ratio"],
            [
                [
                    f"validate paper_3x2, {t['robust_validate_members']} members, 1 process",
                    f"{t['nominal_replay_s']:.2f} per member",
                    f"{t['robust_validate_jobs1_s']:.2f}",
                    f"{t['robust_validate_jobs1_s'] / per_member:.2f} per member",
                ],
                [
                    f"validate paper_3x2, {t['robust_validate_members']} members, 2 processes",
                    f"{t['nominal_replay_s']:.2f} per member",
                    f"{t['robust_validate_jobs2_s']:.2f}",
                    f"{t['robust_validate_jobs2_s'] / per_member:.2f} per member",
                ],
                *[
                    [
                        f"plan --robust tamp {label} ({t[f'{label}_robust_status']}, "
                        f"{t[f'{label}_robust_sets']} sets vs {t[f'{label}_plan_sets']})",
                        f"{t[f'{label}_plan_s']:.2f}",
                        f"{t[f'{label}_robust_plan_s']:.2f} "
                        f"(search {t[f'{label}_robust_search_s']})",
                        f"{t[f'{label}_robust_plan_s'] / t[f'{label}_plan_s']:.2f} (search "
                        f"{(t[f'{label}_robust_search_s'] or 0) / t[f'{label}_plan_s']:.2f})",
                    ]
                    for label in ("paper_3x2", "bay20")
                    if f"{label}_robust_plan_s" in t
                ],
            ],
        )
        first = OUT / "timing-first.json"
        if first.exists():
            f = json.loads(first.read_text())
            lines += [
                "",
                f"An earlier run of the same cases (`{first.relative_to(ROOT)}`, beside the sweep "
                f"and without the warm-up replay) measured {f['nominal_replay_s']:.2f} s for the "
                f"first nominal replay, {f['robust_validate_jobs1_s']:.1f} s for the robust "
                f"validation in 1 process and {f['robust_validate_jobs2_s']:.1f} s in 2: on a "
                "2-core machine shared with others, starting the workers (about 12 s each "
                "measured alone) and competing for the cores can cost more than the second "
                "process gains. The numbers are indicative only.",
            ]
        lines.append("")
    if rows:
        lines += ["## Are nominal plans robust?", "", SWEEP_TEXT.strip(), ""]
        for level in LEVELS:
            valid = [r for r in rows if r.get("valid") and level in r]
            robust = sum(r[level]["robust"] for r in valid)
            tried = [r[level]["robust_plan"] for r in valid if "robust_plan" in r[level]]
            whole = sum(t["robust"] for t in tried)
            corners_only = sum(t["status"] == "solved" and not t["robust"] for t in tried)
            timeouts = sum(t["status"] == "timeout" for t in tried)
            lines.append(
                f"- {level}: {robust} of {len(valid)} valid nominal plans are robust; "
                f"`--robust` was tried on {len(tried)} of the others: {whole} robust on the "
                f"whole ensemble, {corners_only} holding at every corner but failing a "
                f"sample, {timeouts} timed out, {len(tried) - whole - corners_only - timeouts} "
                "without a plan."
            )
        lines.append("")
        for level in LEVELS:
            lines += [f"### {level}", ""]
            table = []
            for suite in ("shipped", *SUITES):
                for planner in PLANNERS:
                    mine = [r for r in rows if r["suite"] == suite and r["planner"] == planner]
                    if not mine:
                        continue
                    valid = [r for r in mine if r.get("valid") and level in r]
                    robust = [r for r in valid if r[level]["robust"]]
                    slack = [
                        r[level]["worst_slack"]
                        for r in valid
                        if r[level]["worst_slack"] is not None
                    ]
                    fixed = [r for r in valid if r[level].get("robust_plan", {}).get("robust")]
                    tried = [r for r in valid if "robust_plan" in r[level]]
                    extra = [r[level]["robust_plan"]["sets"] - r["sets"] for r in fixed]
                    ratio = [
                        r[level]["robust_plan"]["time_s"] / max(r["plan_s"], 1e-3) for r in fixed
                    ]
                    table.append(
                        [
                            suite,
                            planner,
                            f"{len(valid)}/{len(mine)}",
                            f"{len(robust)}/{len(valid)}" if valid else "-",
                            _median(slack) if slack else "-",
                            f"{len(fixed)}/{len(tried)}" if tried else "-",
                            _median([float(x) for x in extra]) if extra else "-",
                            _median(ratio) if ratio else "-",
                        ]
                    )
            lines += _md_table(
                [
                    "suite",
                    "planner",
                    "valid plans",
                    "robust of valid",
                    "median worst slack [m]",
                    "--robust finds one",
                    "median extra sets",
                    "median time ratio",
                ],
                table,
            )
            lines.append("")
        lines += ["### Nominal plans that are not robust", ""]
        detail = []
        for r in rows:
            for level in LEVELS:
                e = r.get(level)
                if e and not e["robust"]:
                    rp = e.get("robust_plan")
                    found = (
                        "-"
                        if rp is None
                        else (
                            f"{rp['status']}, {rp['sets']} sets, {rp['time_s']:.1f} s"
                            + (", robust" if rp["robust"] else f", share {rp['share']}")
                        )
                    )
                    detail.append(
                        [
                            r["problem"],
                            r["planner"],
                            level,
                            f"{e['share']:.2f}",
                            "-" if e["worst_slack"] is None else f"{e['worst_slack']:.3f}",
                            ", ".join(e["failing"]) or "-",
                            found,
                        ]
                    )
        lines += (
            _md_table(
                [
                    "problem",
                    "planner",
                    "uncertainty",
                    "share",
                    "worst slack [m]",
                    "failing members",
                    "--robust",
                ],
                detail,
            )
            if detail
            else ["none"]
        )
        lines.append("")
    lines += [DOC_TAIL.strip(), ""]
    (ROOT / "docs" / "robustness.md").write_text("\n".join(lines))
    print("wrote docs/robustness.md")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="what", required=True)
    p = sub.add_parser("sweep")
    p.add_argument("--jobs", type=int, default=2)
    p.add_argument("--time-limit", type=float, default=30.0)
    p.add_argument("--robust-limit", type=float, default=60.0)
    p.add_argument("--members", type=int, default=4)
    p = sub.add_parser("timing")
    p.add_argument("--repeats", type=int, default=1)
    p.add_argument("--time-limit", type=float, default=120.0)
    p.add_argument("--cases", default="validate,paper_3x2,bay20")
    sub.add_parser("write")
    args = parser.parse_args(argv)
    {"sweep": sweep, "timing": timing, "write": write}[args.what](args)
    return 0


if __name__ == "__main__":
    sys.exit(main())
