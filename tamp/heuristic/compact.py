"""Merging adjacent action sets that cannot interact (a post-pass of the heuristic planner).

Cables are mechanically independent (interlinks carry no load), so two consecutive sets
whose actions involve disjoint manipulators and disjoint cables reach the same state applied
together as one after the other; only the intermediate state disappears. The planner
replays the merged plan and keeps it only if it is valid.
"""

from __future__ import annotations

from collections.abc import Iterable

from domain.plan import Action, ActionSet, ClampCable, GraspCable, ReleaseManipulator


def touched(actions: Iterable[Action], holding: dict[str, str]) -> tuple[set[str], set[str]]:
    """The (manipulators, cables) an action set involves; ``holding`` maps manipulator →
    held cable before the set."""
    mans: set[str] = set()
    cables: set[str] = set()
    for a in actions:
        m = a.manipulator
        mans.add(m)
        if isinstance(a, GraspCable | ClampCable):
            cables.add(a.cable)
        elif m in holding:
            cables.add(holding[m])
    return mans, cables


def compact_sets(sets: Iterable[ActionSet]) -> tuple[ActionSet, ...]:
    """``sets`` with every set merged into its predecessor when they share no manipulator
    and no cable (greedily, so a merged set keeps absorbing)."""
    holding: dict[str, str] = {}
    out: list[list[Action]] = []
    last_mans: set[str] = set()
    last_cables: set[str] = set()
    for actions in sets:
        mans, cables = touched(actions, holding)
        if out and not (mans & last_mans) and not (cables & last_cables):
            out[-1].extend(actions)
            last_mans |= mans
            last_cables |= cables
        else:
            out.append(list(actions))
            last_mans, last_cables = mans, cables
        for a in actions:
            if isinstance(a, GraspCable):
                holding[a.manipulator] = a.cable
            elif isinstance(a, ClampCable | ReleaseManipulator):
                holding.pop(a.manipulator, None)
    return tuple(tuple(s) for s in out)
