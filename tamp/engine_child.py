"""A symbolic engine in a fresh interpreter: ``python -m tamp.engine_child`` (internal).

Reads ``{"engine": NAME, "domain": PDDL, "problem": PDDL}`` as JSON on stdin, solves the
problem through unified-planning's ``OneshotPlanner``, and writes ``{"plan": [[action,
[object, ...]], ...]}`` or ``{"reason": "..."}`` as JSON on stdout. The parent
(:mod:`tamp.symbolic_planner`) starts it with ``PYTHONHASHSEED=0`` so that engines which
iterate hash-ordered sets (pyperplan's grounding) give the same plan in every run, and kills
it at the timeout (pyperplan ignores UP's).
"""

from __future__ import annotations

import json
import sys
import warnings
from typing import Any

from unified_planning.engines import PlanGenerationResultStatus
from unified_planning.io import PDDLReader

from domain.symbolic import symbolic_environment

_SOLVED = (
    PlanGenerationResultStatus.SOLVED_SATISFICING,
    PlanGenerationResultStatus.SOLVED_OPTIMALLY,
)


def solve_text(engine: str, domain: str, problem: str) -> dict[str, Any]:
    """Solve the PDDL texts with UP engine ``engine``: {'plan': [...]} or {'reason': ...}."""
    try:
        model = PDDLReader(symbolic_environment()).parse_problem_string(domain, problem)
        with model.environment.factory.OneshotPlanner(name=engine) as planner:
            result = planner.solve(model)
    except Exception as exc:  # reported to the parent as a planning failure
        return {"reason": f"{engine} failed: {exc}", "status": "error"}
    if result.status in _SOLVED and result.plan is not None:
        plan = [
            [ai.action.name, [str(v.object().name) for v in ai.actual_parameters]]
            for ai in result.plan.actions
        ]
        return {"plan": plan}
    timeout = result.status is PlanGenerationResultStatus.TIMEOUT
    return {
        "reason": result.status.name.lower().replace("_", " "),
        "status": "timeout" if timeout else "no-plan",
    }


def main() -> None:
    warnings.simplefilter("ignore")
    request = json.load(sys.stdin)
    json.dump(solve_text(request["engine"], request["domain"], request["problem"]), sys.stdout)


if __name__ == "__main__":
    main()
