"""The initial state's geometric rules (docs/format.md): no taut segment, every interlink slack."""

from __future__ import annotations

from domain.checks import ViolationKind, state_violations
from domain.errors import InputError
from domain.model import Problem
from domain.shapes import Mechanics
from domain.state import State, initial_state


def check_initial_state(problem: Problem, mechanics: Mechanics | None = None) -> State:
    """Solve the initial state of ``problem`` and return it.

    Raises :class:`InputError` naming the first taut segment, segment without equilibrium
    or unstable one (field ``cables[i].supports``) or taut interlink (field
    ``interlinks[i]``): such a problem is infeasible from the start.
    """
    mech = mechanics if mechanics is not None else Mechanics(problem)
    state = initial_state(problem, mech)
    order = {"taut": 0, "no_equilibrium": 0, "unstable": 1, "interlink": 2}
    found = sorted(state_violations(problem, state), key=lambda v: order.get(v.kind, 3))
    for v in found:
        if v.kind is ViolationKind.INTERLINK:
            i = [link.id for link in problem.interlinks].index(v.ids[0])
            raise InputError(
                problem.source,
                f"interlinks[{i}]",
                f"interlink {v.ids[0]} is taut in the initial state: "
                f"{v.values['distance']:.3f} m >= {v.values['limit']:.3f} m",
            )
        if v.kind in (ViolationKind.TAUT, ViolationKind.NO_EQUILIBRIUM, ViolationKind.UNSTABLE):
            i = [c.id for c in problem.cables].index(v.ids[0])
            raise InputError(
                problem.source, f"cables[{i}].supports", f"infeasible initial state: {v.message}"
            )
    return state
