"""Suite verdicts with the out-of-plane stability check on and off (issue 21, item 3).

Run: ``.venv/bin/python bench/out_of_plane_verdicts.py run on|off -o ROWS.jsonl
[dlotamp bench options ...] SUITE ...`` runs ``dlotamp bench`` in this process (the
``serial`` executor) with the shape solvers' default ``SolverOptions(out_of_plane=...)``
set, so the planners, the initial-state check and the validator all see it; then
``.venv/bin/python bench/out_of_plane_verdicts.py compare ON.jsonl OFF.jsonl`` prints,
per problem and planner, the status, both verdicts and action sets of both runs, and which
differ. ``--plans DIR`` keeps the plans (``dlotamp validate`` replays the ones made with the
check off under the default check, which is on); ``... cross ON.jsonl OFF.jsonl PLANS_ON
PLANS_OFF`` replays the plans of every row whose status or verdict differs with 5 motion
samples under the check on and off and prints each verdict and first violation.
"""

from __future__ import annotations

import sys
from pathlib import Path

import geometry.solve
from geometry import SolverOptions
from tamp.cli.main import main as cli_main
from tamp.suite.compare import facts, paired, read_rows


def run(check: str, argv: list[str]) -> int:
    if check not in ("on", "off"):
        print(f"out_of_plane_verdicts: expected on or off, got {check!r}", file=sys.stderr)
        return 2
    geometry.solve.DEFAULT_OPTIONS = SolverOptions(out_of_plane=check == "on")
    return cli_main(["bench", "--executor", "serial", *argv])


def compare(on_path: Path, off_path: Path) -> int:
    pairs = paired(read_rows(on_path), read_rows(off_path))
    head = f"{'suite/problem':<40}{'planner':<11}"
    print(f"{head}{'on: status valid motion sets':<34}{'off: the same':<34}")
    for pair in pairs:
        mark = "  <- VERDICT differs" if pair.verdict_differs else ""
        mark = mark or ("  <- differs" if pair.differs else "")
        name = f"{Path(pair.key[0]).parent.name}/{Path(pair.key[0]).stem}"
        both = "".join(f"{' '.join(map(str, facts(r))):<34}" for r in (pair.a, pair.b))
        print(f"{name:<40}{pair.key[1]:<11}{both}{mark}")
    changed = sum(p.verdict_differs for p in pairs)
    print(f"{len(pairs)} rows; {changed} differ in status or verdict")
    return 0


def cross(on_path: Path, off_path: Path, plans_on: Path, plans_off: Path) -> int:
    """Each plan of a row whose status or verdict differs, replayed with 5 motion samples
    under the check on and off: its verdict and first violation."""
    from domain import load_plan, load_problem, validate_plan

    for pair in paired(read_rows(on_path), read_rows(off_path)):
        key = pair.key
        if pair.a is None or pair.b is None or not pair.verdict_differs:
            continue
        problem = load_problem(Path(key[0]))
        for made, folder in (("on", plans_on), ("off", plans_off)):
            plan_path = folder / f"{problem.name}--{key[1]}--seed{key[2]}.json"
            if not plan_path.is_file():
                print(f"{problem.name} {key[1]}: no plan made with the check {made}")
                continue
            for check in (True, False):
                geometry.solve.DEFAULT_OPTIONS = SolverOptions(out_of_plane=check)
                report = validate_plan(problem, load_plan(plan_path), motion_samples=5)
                first = report.violations[0] if report.violations else None
                where = "" if first is None else f" set {first.step}: {first.message}"
                print(f"{problem.name} {key[1]} plan made {made}, replayed "
                      f"{'on' if check else 'off'}: valid {report.valid}{where}")  # fmt: skip
    geometry.solve.DEFAULT_OPTIONS = SolverOptions()
    return 0


def main(argv: list[str] | None = None) -> int:
    args = sys.argv[1:] if argv is None else argv
    if len(args) == 5 and args[0] == "cross":
        return cross(*(Path(a) for a in args[1:]))
    if len(args) >= 2 and args[0] == "run":
        return run(args[1], args[2:])
    if len(args) == 3 and args[0] == "compare":
        return compare(Path(args[1]), Path(args[2]))
    print(__doc__, file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main())
