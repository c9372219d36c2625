"""What kind of answer each planner gives, per problem, and how far from optimal (issue 19).

Run: ``.venv/bin/python bench/answers.py RESULTS.jsonl [RESULTS.jsonl ...] [--opt OPT.jsonl]``
on the results files of ``dlotamp bench`` (``--opt``: files of ``dlotamp bench --optimize``,
whose planners get the suffix ``-opt``). Prints, as markdown:

* one row per problem and a column per planner: the answer kind (``Row.answer``,
  :class:`tamp.planner.Answer`, abbreviated below the table), action sets, the lower bound
  and gap (``counters.lower_bound``, ``counters.gap``) and the wall time;
* per planner: how many problems got each answer kind, and on how many solved ones the gap
  is 0;
* for each planner other than ``heuristic``, on the problems both solve with a plan valid
  with motion samples: the median and worst ratio of its wall time to the heuristic's, and
  of its time to its first plan (``counters.first_plan_ms``) to the heuristic's time (issue
  19's target: <= 3 where the heuristic's plan is valid with motion samples).

Times are wall times of a shared machine: compare them within one run of the script.
"""

from __future__ import annotations

import argparse
import statistics
from collections import Counter
from pathlib import Path

from tamp.planning import Answer
from tamp.suite.compare import read_rows, side_by_side
from tamp.suite.rows import Row, RowStatus

SHORT = {
    Answer.SOLVED_OPTIMALLY: "opt",
    Answer.SOLVED_SATISFICING: "sat",
    Answer.UNSOLVABLE_PROVEN: "proven",
    Answer.UNSOLVABLE_INCOMPLETELY: "exhausted",
    Answer.TIMEOUT: "timeout",
    Answer.INTERNAL_ERROR: "error",
}
"""Answer kind → the abbreviation in the table's cells."""


def good(row: Row | None) -> bool:
    """A plan valid with motion samples."""
    return row is not None and row.status is RowStatus.SOLVED and bool(row.motion_valid)


def cell(row: Row | None) -> str:
    if row is None:
        return "-"
    kind = SHORT[Answer(row.answer)] if row.answer is not None else row.status.value
    if row.status is not RowStatus.SOLVED:
        return f"{kind} · {row.time_s:.1f} s"
    lb, gap = row.counters.get("lower_bound"), row.counters.get("gap")
    bound = "" if lb is None else f" ≥{lb}" + ("" if gap is None else f" gap {gap}")
    ends = "" if row.motion_valid else " (ends)"
    return f"{kind} {row.action_sets}{bound} · {row.time_s:.1f} s{ends}"


def ratios(
    rows: dict[tuple[str, str], Row], files: list[str], planner: str, first: bool
) -> list[tuple[float, str]]:
    """``planner``'s time (to its first plan when ``first``) over the heuristic's, on the
    problems where both have a plan valid with motion samples."""
    out = []
    for f in files:
        mine, h = rows.get((f, planner)), rows.get((f, "heuristic"))
        if not (good(mine) and good(h)) or mine is None or h is None or h.time_s <= 0:
            continue
        took = mine.counters.get("first_plan_ms", 0) / 1000 if first else mine.time_s
        if first and "first_plan_ms" not in mine.counters:
            continue
        out.append((took / h.time_s, f))
    return sorted(out)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("results", nargs="+", type=Path)
    parser.add_argument("--opt", nargs="*", type=Path, default=[])
    args = parser.parse_args()
    rows = [r for p in args.results for r in read_rows(p)]
    rows += [r for p in args.opt for r in read_rows(p, "-opt")]
    table = side_by_side(rows)
    planners, files, by = table.planners, table.files, table.cells
    print("| problem | links | arms | " + " | ".join(planners) + " |")
    print("|---|---|---|" + "---|" * len(planners))
    for f in files:
        any_row = table.any(f)
        name = f.split("suites/")[-1]
        sizes = f"{any_row.interlinks} | {any_row.manipulators}"
        print(f"| {name} | {sizes} | " + " | ".join(cell(by.get((f, p))) for p in planners) + " |")
    print()
    print(
        "Cells: answer, action sets, ≥ lower bound and gap, wall time; "
        + ", ".join(f"{v} = {k.value}" for k, v in SHORT.items())
        + "; (ends): valid at the set ends only, not with motion samples."
    )
    print()
    print("| planner | " + " | ".join(k.value for k in SHORT) + " | other | solved with gap 0 |")
    print("|---|" + "---|" * (len(SHORT) + 2))
    for p in planners:
        mine = [r for r in rows if r.planner == p]
        kinds = Counter(Answer(r.answer) for r in mine if r.answer is not None)
        other = len(mine) - sum(kinds[k] for k in SHORT)
        solved = [r for r in mine if r.status is RowStatus.SOLVED]
        zero = sum(r.counters.get("gap") == 0 for r in solved)
        cells = [str(kinds[k]) for k in SHORT] + [str(other), f"{zero} of {len(solved)}"]
        print(f"| {p} | " + " | ".join(cells) + " |")
    print()
    print("| planner / heuristic | problems | median | worst | worst on |")
    print("|---|---|---|---|---|")
    for p in planners:
        if p == "heuristic":
            continue
        for first in (False, True):
            rs = ratios(by, files, p, first)
            if not rs:
                continue
            what = "time to first plan" if first else "wall time"
            median = statistics.median(r for r, _ in rs)
            worst, where = rs[-1]
            name = where.split("suites/")[-1]
            print(f"| {p}: {what} | {len(rs)} | {median:.2f} | {worst:.2f} | {name} |")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
