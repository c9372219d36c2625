"""The per-problem comparison table of one or more ``dlotamp bench`` results files.

Run: ``.venv/bin/python bench/results_table.py RESULTS.jsonl [OPT.jsonl]``. The first file
gives a column per planner; a second file, from ``dlotamp bench --optimize``, adds a
column per planner suffixed ``-opt``. A cell is "N sets, T s" for a valid plan ("(ends)"
when it is valid only at the set ends, not with motion samples), else the status and time.
Below the table: per column, the problems solved, valid with motion samples, no-plan and
timeout; and for each ``-opt`` column, its action sets minus the heuristic's where both
solve (the largest difference first).
"""

from __future__ import annotations

import sys
from collections import Counter
from pathlib import Path

from tamp.suite.compare import read_rows, side_by_side
from tamp.suite.rows import Row, RowStatus


def cell(row: Row | None) -> str:
    if row is None:
        return "-"
    if row.status is RowStatus.SOLVED and row.valid:
        ends = "" if row.motion_valid else " (ends)"
        return f"{row.action_sets} sets, {row.time_s:.2f} s{ends}"
    return f"{row.status.value} ({row.time_s:.1f} s)"


def main(argv: list[str]) -> int:
    if not 1 <= len(argv) <= 2:
        print(__doc__)
        return 2
    rows = read_rows(Path(argv[0]))
    if len(argv) == 2:
        rows += read_rows(Path(argv[1]), "-opt")
    table = side_by_side(rows)
    planners, files, by = table.planners, table.files, table.cells
    print("| problem | cables | arms | links | " + " | ".join(planners) + " |")
    print("|---|---|---|---|" + "---|" * len(planners))
    for f in files:
        any_row = table.any(f)
        name = f.removeprefix("problems/").removeprefix("suites/")
        sizes = f"{any_row.cables} | {any_row.manipulators} | {any_row.interlinks}"
        print(f"| {name} | {sizes} | " + " | ".join(cell(by.get((f, p))) for p in planners) + " |")
    print()
    print("| planner | solved | valid with motion samples | no-plan | timeout | other |")
    print("|---|---|---|---|---|---|")
    for p in planners:
        mine = [r for r in rows if r.planner == p]
        solved = sum(r.status is RowStatus.SOLVED and r.valid for r in mine)
        motion = sum(r.status is RowStatus.SOLVED and r.valid and r.motion_valid for r in mine)
        status = Counter(r.status for r in mine)
        no_plan, timeout = status[RowStatus.NO_PLAN], status[RowStatus.TIMEOUT]
        counts = [solved, motion, no_plan, timeout, len(mine) - solved - no_plan - timeout]
        print(f"| {p} | " + " | ".join(map(str, counts)) + " |")
    for p in planners:
        if not p.endswith("-opt") or "heuristic" not in planners:
            continue
        diffs = []
        for f in files:
            a, h = by.get((f, p)), by.get((f, "heuristic"))
            if a and h and a.valid and h.valid:
                diffs.append((a.action_sets - h.action_sets, f))
        diffs.sort(reverse=True)
        worse = [d for d in diffs if d[0] > 0]
        print()
        print(
            f"{p} − heuristic, action sets, on the {len(diffs)} problems both solve: "
            f"largest {diffs[0][0] if diffs else 0}, smallest {diffs[-1][0] if diffs else 0}, "
            f"more sets on {len(worse)}" + (f" ({', '.join(f for _, f in worse)})" if worse else "")
        )
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
