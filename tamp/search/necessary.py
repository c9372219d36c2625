"""Necessary conditions for a plan, checked before the search: proofs of "no plan"
(:class:`tamp.planner.Proof`; the answer is ``UNSOLVABLE_PROVEN``).

Both rest on facts the oracle checks exactly: a clamped reference point sits at its clamp,
a cable whose boundary conditions are those of the initial state (its supports: no grasp,
no clamp) has its initial shape (the assumption the duplicate key already makes), and a
state with an interlink at or above its usable length is rejected. A link **pins** a goal
reference r of cable c to a partner cable c' when one end sits at r's arc length and the
other end, on c' at rest, is at least the usable length away from r's clamp: clamping r
tears it unless c' is moved too.

* **The goal state.** A plan ends with every manipulator free and, within the strategy set,
  only goal references clamped. So a pinned partner with no goal reference is at rest at
  the end, and the link is taut there; so is a link between two goal references whose
  clamps lie at least its usable length apart. And a cable's boundary conditions at the
  end are its supports and its goal clamps, exactly at their poses: two neighbours among
  them whose chord is at least ``taut_ratio`` times the arc between them make a taut
  segment there, whatever the shape (more clamps would not help: split a taut segment in
  two and one part is still taut, since the chords add up to at least the whole chord).
* **The goal state, solved.** The goal state's boundary conditions are fixed by the
  problem (supports and goal clamps), so it is solved once, before the search: an interlink
  it tears, wherever the interlink sits, or a taut segment refutes every plan (up to the
  branch: the goal state is solved cold, on the lowest-energy stable branch of
  docs/shape-model.md, as the validator would reach it without history).
* **The first clamp.** Before the first set that clamps anything every cable keeps its
  supports, so at the end of that set each cable neither clamped in it nor held is at rest.
  A set that clamps the references Q (one manipulator each) therefore needs one more
  manipulator, holding it at the set's end, for each cable a reference of Q pins that has
  no reference in Q: ``|Q| + |pinned(Q) − cables(Q)|`` manipulators in all. When every Q
  needs more than there are, no plan exists.

The minimum over Q is found by a depth-first search over "connected" sets (each reference
added lies on a cable the set already pins: adding one elsewhere never lowers the count),
of at most as many references as manipulators, within a budget of sets; when the budget
runs out the check is inconclusive, never wrong.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from domain.checks import ViolationKind
from domain.goal import goal_violations
from domain.model import Problem
from domain.shapes import Mechanics
from domain.state import State
from tamp.planning import Proof

SLACK = 1e-6
"""Distance [m] beyond the usable length a pinned link must reach: a clamped point matches
its clamp only to the shape solver's tolerance, and the proof must not rest on that."""

BUDGET = 20_000
"""Sets of first clamps the search for a cheap one may visit before it gives up."""


@dataclass(frozen=True, slots=True)
class Pin:
    """Interlink ``link`` ends at goal reference ``reference`` of ``cable`` and on
    ``partner``, and is taut when that reference is clamped and ``partner`` is at rest."""

    reference: str
    cable: str
    link: str
    partner: str


def pins(problem: Problem, state: State) -> list[Pin]:
    """Every pin of the goal references of ``problem``, with ``state`` the initial state
    (its shapes are the cables at rest), in interlink order."""
    margin = problem.tolerances.interlink_margin
    goal = {g.reference for g in problem.goal}
    out = []
    for link in problem.interlinks:
        for end, other in (link.ends, link.ends[::-1]):
            if end.cable == other.cable:
                continue
            cable = problem.cable(end.cable)
            for ref in cable.reference_points:
                if ref.id not in goal or abs(ref.s - end.s) > 1e-9:
                    continue
                at = problem.clamp(ref.clamp).pose.position
                rest = state.shapes[other.cable].point(other.s)
                if float(np.linalg.norm(at - rest)) >= link.length - margin + SLACK:
                    out.append(Pin(ref.id, cable.id, link.id, other.cable))
    return out


def goal_conflict(problem: Problem, state: State) -> str:
    """Why the goal state itself breaks an interlink, found without solving it (see the
    module docstring), or ''."""
    margin = problem.tolerances.interlink_margin
    clamp_at = {}
    for g in problem.goal:
        ref = problem.cable(g.cable).reference(g.reference)
        clamp_at[(g.cable, ref.s)] = (ref.id, problem.clamp(ref.clamp).pose.position)
    for link in problem.interlinks:
        a, b = (clamp_at.get((e.cable, e.s)) for e in link.ends)
        if a is None or b is None:
            continue
        if float(np.linalg.norm(a[1] - b[1])) >= link.length - margin + SLACK:
            return f"interlink {link.id} is taut once {a[0]} and {b[0]} are clamped"
    taut = taut_goal_segment(problem)
    if taut:
        return taut
    with_goal = {g.cable for g in problem.goal}
    for pin in pins(problem, state):
        if pin.partner not in with_goal:
            return (
                f"interlink {pin.link} is taut at the goal: {pin.reference} clamped, "
                f"{pin.partner} at rest"
            )
    return ""


def taut_goal_segment(problem: Problem) -> str:
    """The first segment between neighbouring supports and goal clamps of a cable that is
    taut at the goal (chord ≥ ``taut_ratio`` · arc, the validator's rule), said as the
    validator says it, or ''."""
    ratio = problem.tolerances.taut_ratio
    goal = {g.reference for g in problem.goal}
    for cable in problem.cables:
        fixed = [(sp.s, f"support at s={sp.s:g}", sp.pose.position) for sp in cable.supports]
        fixed += [
            (r.s, f"{r.id}'s clamp {r.clamp}", problem.clamp(r.clamp).pose.position)
            for r in cable.reference_points
            if r.id in goal
        ]
        fixed.sort(key=lambda f: f[0])
        for (sa, a, pa), (sb, b, pb) in zip(fixed, fixed[1:], strict=False):
            chord = float(np.linalg.norm(pb - pa))
            if sb > sa and chord >= ratio * (sb - sa):
                return (
                    f"cable {cable.id} is taut at the goal between {a} and {b}: chord "
                    f"{chord:.3f} m >= {ratio} x arc {sb - sa:.3f} m"
                )
    return ""


def first_clamp_need(problem: Problem, found: list[Pin]) -> int | None:
    """The fewest manipulators the first set that clamps anything needs, capped at one more
    than the problem has; None when the search for it ran out of :data:`BUDGET`."""
    cap = len(problem.manipulators) + 1
    cable_of = {g.reference: g.cable for g in problem.goal}
    refs_on: dict[str, list[str]] = {}
    for g in problem.goal:
        refs_on.setdefault(g.cable, []).append(g.reference)
    pinned: dict[str, set[str]] = {r: set() for r in cable_of}
    for pin in found:
        pinned[pin.reference].add(pin.partner)

    def need(q: frozenset[str]) -> tuple[int, set[str]]:
        cables = {cable_of[r] for r in q}
        loose = set().union(*(pinned[r] for r in q)) - cables
        return len(q) + len(loose), loose

    best = cap
    seen: set[frozenset[str]] = set()
    stack = [frozenset([r]) for r in cable_of]
    while stack:
        q = stack.pop()
        if q in seen:
            continue
        seen.add(q)
        if len(seen) > BUDGET:
            return None
        n, loose = need(q)
        best = min(best, n)
        if best < cap:
            return best  # one set small enough: the check proves nothing
        if len(q) < cap - 1:
            stack += [q | {r} for c in sorted(loose) for r in refs_on.get(c, ())]
    return best


def solved_goal_conflict(problem: Problem, mech: Mechanics | None = None) -> str:
    """Why the goal state, solved once (:func:`domain.goal.goal_state`: supports and goal
    clamps, nothing held), breaks a rule wherever it sits: an interlink at least
    :data:`SLACK` beyond its usable length, or a taut segment (chord ≥ ``taut_ratio`` · arc);
    '' when it breaks none. A piece the solver leaves unsolved proves nothing here (the
    search decides), nor does a manipulator out of reach (it may move)."""
    for v in goal_violations(problem, mech):
        torn = (
            v.kind is ViolationKind.INTERLINK and v.values["distance"] >= v.values["limit"] + SLACK
        )
        if torn or v.kind is ViolationKind.TAUT:
            return f"{v.message} at the goal state (its supports and goal clamps, solved once)"
    return ""


def refutation(
    problem: Problem, state: State, mech: Mechanics | None = None
) -> tuple[Proof, str] | None:
    """The necessary condition of the module docstring that fails from the initial
    ``state``, with why in words; None when none fails (the search decides). ``mech``: the
    shape memo to solve the goal state with (a fresh one when None)."""
    if any(m.holding is not None for m in state.manipulators.values()) or state.clamped:
        return None  # the conditions are stated for the initial state of a problem file
    why = goal_conflict(problem, state)
    if why:
        return Proof.GOAL_CLAMPS, why
    why = solved_goal_conflict(problem, mech)
    if why:
        return Proof.GOAL_STATE, why
    why = first_clamp_reason(problem, state)
    return (Proof.FIRST_CLAMP, why) if why else None


def no_plan_reason(problem: Problem, state: State, mech: Mechanics | None = None) -> str:
    """Why no plan exists within the strategy set from the initial ``state``
    (:func:`refutation`), or '' when the conditions prove nothing."""
    found = refutation(problem, state, mech)
    return found[1] if found is not None else ""


def first_clamp_reason(problem: Problem, state: State) -> str:
    """Why the first set that clamps anything needs more manipulators than there are (the
    module docstring), or ''."""
    if not problem.goal:
        return ""
    found = pins(problem, state)
    need = first_clamp_need(problem, found)
    m = len(problem.manipulators)
    if need is None or need <= m:
        return ""
    by_ref: dict[str, list[Pin]] = {}
    for pin in found:
        by_ref.setdefault(pin.reference, []).append(pin)
    parts = []
    for ref, ps in list(by_ref.items())[:6]:
        links = " and ".join(f"interlink {p.link}" for p in ps)
        partners = ", ".join(dict.fromkeys(p.partner for p in ps))
        parts.append(f"clamping {ref} tears {links} unless {partners} move with it")
    return (
        f"the first clamp needs at least {need} manipulators, there are {m} ("
        + "; ".join(parts)
        + ")"
    )
