"""Incremental generation of candidate sets: a beam over partial action sets.

With m manipulators of k options each, the candidate sets of a node number (k + 1)^m; a
bay of 20 cables and 4 free manipulators has about 3·10⁶ at its root. When the product is
above ``SearchOptions.enumerate_limit`` the successor function builds sets one
manipulator at a time instead, in order of usefulness (holding manipulators first: their
clamps are what progress means; then free ones), and keeps after each manipulator the
``beam_width`` best partial sets by the same priority the frontier uses (the estimate of
the symbolic child and the preview of the interlinks it tears). Partial sets that differ
only by which of two interchangeable manipulators does what are one set (their
:func:`set_signature` is the same), so the beam is not filled with permutations.

The beam is a generator of candidates, not a search: it gives up completeness on the
instances it is used for (large ones), the exact enumeration keeps it on small ones.
"""

from __future__ import annotations

from collections.abc import Callable, Hashable, Sequence

from domain.model import Problem
from domain.plan import Action, ClampCable, GraspCable, ReleaseManipulator, RepositionManipulator
from domain.state import State

DOOMED_LOOKS = 8
"""How many times the beam width of sets the beam looks through, after each manipulator,
for sets not known to fail (:func:`beam_sets` with ``doomed``)."""

Choice = tuple[str, Action]
"""(macro name, action) of one manipulator."""
Chosen = tuple[Choice, ...]
"""A partial or complete action set, as the choices of the manipulators that act."""


def action_signature(action: Action) -> tuple[object, ...]:
    """What ``action`` does, without naming its manipulator."""
    if isinstance(action, GraspCable):
        return ("grasp", action.cable, action.grip)
    if isinstance(action, ClampCable):
        return ("clamp", action.clamp)
    if isinstance(action, ReleaseManipulator):
        return ("release",)
    assert isinstance(action, RepositionManipulator)
    p = action.pose
    return ("reposition", *map(float, p.position), *map(float, p.tangent), float(p.roll))


def identities(problem: Problem, state: State) -> dict[str, Hashable]:
    """Manipulator id → what distinguishes it in ``state``: its reach and what it holds.
    Two free manipulators of the same reach are interchangeable (a free manipulator's pose
    matters to no action the macros emit)."""
    return {m.id: (repr(m.reach), state.manipulators[m.id].holding) for m in problem.manipulators}


def set_signature(chosen: Chosen, ident: dict[str, Hashable]) -> tuple[object, ...]:
    """The identity of an action set up to swapping interchangeable manipulators."""
    return tuple(sorted((repr(ident[a.manipulator]), action_signature(a)) for _, a in chosen))


def collides(chosen: Chosen, action: Action) -> bool:
    """True when ``action`` takes a grip or a clamp ``chosen`` already takes."""
    if isinstance(action, GraspCable):
        return any(
            isinstance(a, GraspCable) and (a.cable, a.grip) == (action.cable, action.grip)
            for _, a in chosen
        )
    if isinstance(action, ClampCable):
        return any(isinstance(a, ClampCable) and a.clamp == action.clamp for _, a in chosen)
    return False


def usefulness_order(state: State, per_m: Sequence[tuple[str, list[Choice]]]) -> list[int]:
    """Indices of ``per_m`` in the order the beam decides them: holding manipulators
    first, then free ones, fewer options first within each group (file order on ties)."""
    return sorted(
        range(len(per_m)),
        key=lambda i: (state.manipulators[per_m[i][0]].holding is None, len(per_m[i][1]), i),
    )


def beam_sets(
    state: State,
    per_m: Sequence[tuple[str, list[Choice]]],
    ident: dict[str, Hashable],
    width: int,
    score: Callable[[Chosen], tuple[float, ...]],
    complete: Callable[[Chosen], bool],
    doomed: Callable[[Chosen], bool] | None = None,
) -> list[Chosen]:
    """The at most ``width`` best complete sets (by ``score``, lowest first), built one
    manipulator at a time over ``per_m`` (manipulator id, its options); ``score`` ranks a
    partial set, ``complete`` says whether a finished set is admissible, ``doomed`` (when
    given) whether a partial or finished set is already known to fail: those are passed
    over, looking at most :data:`DOOMED_LOOKS` × ``width`` sets after each manipulator.
    Returns them best first; empty when no admissible set survives."""
    order = usefulness_order(state, per_m)
    part: dict[int, tuple[str, tuple[object, ...]]] = {}  # id(action) → its signature part
    for _, choices in per_m:
        for _, a in choices:
            part[id(a)] = (repr(ident[a.manipulator]), action_signature(a))

    def signature(chosen: Chosen) -> tuple[object, ...]:
        return tuple(sorted(part[id(a)] for _, a in chosen))  # = set_signature(chosen, ident)

    beam: list[tuple[tuple[float, ...], Chosen]] = [(score(()), ())]
    for step, i in enumerate(order):
        last = step == len(order) - 1
        _, options = per_m[i]
        seen: set[tuple[object, ...]] = set()
        grown: list[tuple[tuple[float, ...], Chosen]] = []
        for rank, chosen in beam:
            sig = signature(chosen)
            if sig not in seen:
                seen.add(sig)
                if not last or complete(chosen):
                    grown.append((rank, chosen))
            for choice in options:
                if collides(chosen, choice[1]):
                    continue
                longer = (*chosen, choice)
                sig = signature(longer)
                if sig in seen:
                    continue
                seen.add(sig)
                if last and not complete(longer):
                    continue
                grown.append((score(longer), longer))
        grown.sort(key=lambda item: item[0])
        if doomed is not None:
            # a partial set known to fail would make every set grown from it fail the
            # same way, unless a later action changes the conditions around the failure
            kept: list[tuple[tuple[float, ...], Chosen]] = []
            for item in grown[: DOOMED_LOOKS * width]:
                if not item[1] or not doomed(item[1]):
                    kept.append(item)
                    if len(kept) == width:
                        break
            grown = kept
        beam = grown[:width]
    return [chosen for _, chosen in beam if chosen]
