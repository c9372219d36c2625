"""The preview and the estimate of the sets of one expansion, memoised per cable.

The preview of a set (:func:`tamp.search.successors.preview_order`) is a function of each
cable's boundary-condition track (:func:`tamp.search.preview.displacements`), and a track
depends only on the actions on that cable; an interlink's predicted ratio depends only on
the tracks of its two cables. The beam scores thousands of partial sets per node that
differ by one action, so :class:`Scorer` remembers each cable's track by the actions on it
and each interlink's ratio by the tracks of its cables: scoring a set costs a few dict
look-ups per moved cable instead of a shape evaluation per interlink. The numbers are the
ones :func:`~tamp.search.successors.preview_order` and
:func:`~tamp.search.estimate.relaxed_sets` compute (the tests compare them).
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Sequence

from domain.model import Interlink
from domain.plan import Action, ClampCable, GraspCable, ReleaseManipulator
from domain.state import State
from tamp.search.estimate import (
    blended,
    child_facts,
    group_terms,
    relaxed_bound,
    rounded_bound,
)
from tamp.search.index import GoalIndex
from tamp.search.preview import PointOf, Track, displacements, predicted_shift

TrackKey = tuple[int, ...]
"""The actions on one cable, by their number in the :class:`Scorer`."""


class Scorer:
    """Scores the sets of one expansion of ``state`` (mutable: its memos).

    ``point`` gives the positions of the expanded state (memoised by the caller)."""

    def __init__(self, index: GoalIndex, state: State, point: PointOf) -> None:
        self.index, self.state, self.point = index, state, point
        self._number: dict[int, int] = {}
        self._alive: list[Action] = []  # keeps numbered actions alive: their ids stay theirs
        self._cable: list[str | None] = []
        self._tracks: dict[tuple[str, TrackKey], Track | None] = {}
        self._ratios: dict[tuple[str, TrackKey | None, TrackKey | None], float] = {}
        self._clamp_of: dict[tuple[str, str, str], ClampCable | None] = {}
        self._risks: dict[tuple[tuple[str, TrackKey], ...], tuple[int, float]] = {}
        self._points: dict[tuple[str, float], tuple[float, ...]] = {}
        self.holding = {m.id: m.holding for m in state.manipulators.values() if m.holding}
        self.problem = problem = index.problem
        self.margin = problem.tolerances.interlink_margin
        self._goal_items = Counter(g.reference for g in problem.goal)
        self._left = sum(n for r, n in self._goal_items.items() if r not in state.clamped)
        self._arms = len(problem.manipulators)

    def _num(self, action: Action) -> int:
        n = self._number.get(id(action))
        if n is None:
            n = self._number[id(action)] = len(self._alive)
            self._alive.append(action)
            if isinstance(action, GraspCable | ClampCable):
                self._cable.append(action.cable)
            else:
                held = self.holding.get(action.manipulator)
                self._cable.append(held[0] if held else None)
        return n

    def _track(self, cable_id: str, key: TrackKey) -> Track | None:
        memo = (cable_id, key)
        if memo not in self._tracks:
            acts = [self._alive[n] for n in key]
            found = displacements(self.index.problem, self.state, acts, self.point)
            self._tracks[memo] = found.get(cable_id)
        return self._tracks[memo]

    def _ratio(self, link: Interlink, keys: dict[str, TrackKey], tracks: dict[str, Track]) -> float:
        a, b = link.ends
        memo = (link.id, keys.get(a.cable), keys.get(b.cable))
        r = self._ratios.get(memo)
        if r is None:
            pa, pb = self._at(a.cable, a.s), self._at(b.cable, b.s)
            if a.cable in tracks:
                pa = _add(pa, predicted_shift(tracks[a.cable], a.s))
            if b.cable in tracks:
                pb = _add(pb, predicted_shift(tracks[b.cable], b.s))
            r = self._ratios[memo] = math.dist(pa, pb) / (link.length - self.margin)
        return r

    def _at(self, cable_id: str, s: float) -> tuple[float, ...]:
        """The point of ``cable_id`` at arc length ``s`` in the expanded state, as a tuple."""
        memo = (cable_id, s)
        p = self._points.get(memo)
        if p is None:
            p = self._points[memo] = tuple(self.point(cable_id, s).tolist())
        return p

    def risk(self, actions: Sequence[Action]) -> tuple[int, float]:
        """:func:`tamp.search.preview.risk` of ``actions`` from the memos."""
        groups: dict[str, list[int]] = {}
        for a in actions:
            n = self._num(a)
            c = self._cable[n]
            if c is not None:
                groups.setdefault(c, []).append(n)
        keys: dict[str, TrackKey] = {}
        tracks: dict[str, Track] = {}
        for c, nums in groups.items():
            key = tuple(sorted(nums))
            tr = self._track(c, key)
            if tr is not None:
                keys[c], tracks[c] = key, tr
        if not tracks:
            return 0, 0.0
        memo = tuple(sorted(keys.items()))  # grasps that move nothing leave it unchanged
        known = self._risks.get(memo)
        if known is not None:
            return known
        links_of = self.problem.lookup.links_of
        near = {link.id: link for c in tracks for link in links_of[c]}
        taut, worst = 0, 0.0
        for link in near.values():
            ratio = self._ratio(link, keys, tracks)
            taut += ratio >= 1.0
            worst = max(worst, ratio)
        self._risks[memo] = (taut, worst)
        return taut, worst

    def _clamp(self, m_id: str, cable_id: str, grip_id: str) -> ClampCable | None:
        memo = (m_id, cable_id, grip_id)
        if memo not in self._clamp_of:
            refs = self.index.serving_refs(cable_id, grip_id, self.state.clamped)
            clamp = None
            if refs:
                k = self.problem.reference_owner(refs[0])[1].clamp
                clamp = ClampCable(m_id, cable_id, k)
            self._clamp_of[memo] = clamp
        return self._clamp_of[memo]

    def preview_order(self, actions: Sequence[Action]) -> tuple[float, ...]:
        """:func:`tamp.search.successors.preview_order` of ``actions`` from the memos."""
        now, worst = self.risk(actions)
        acting = {a.manipulator for a in actions}
        holding = {a.manipulator: (a.cable, a.grip) for a in actions if isinstance(a, GraspCable)}
        for m_id, held in self.holding.items():
            if m_id not in acting:
                holding[m_id] = held
        later = list(actions)
        clamps = False
        for m_id, (cable_id, grip_id) in holding.items():
            clamp = self._clamp(m_id, cable_id, grip_id)
            if clamp is not None:
                later = [a for a in later if a.manipulator != m_id]
                later.append(clamp)
                clamps = True
        # nothing held serves a reference: the same set, the same risk
        after = self.risk(later)[0] if clamps else now
        return float(now), float(after), worst, -float(len(actions))

    def symbolic_child(
        self, actions: Sequence[Action]
    ) -> tuple[set[str], dict[str, tuple[str, str]]]:
        """:func:`tamp.search.successors.symbolic_child` from the tables."""
        return child_facts(self.state.clamped, self.holding, actions, self._reference_of)

    def _reference_of(self, clamp: str) -> str:
        return self.problem.clamp_owner(clamp)[1].id

    def relaxed(self, actions: Sequence[Action]) -> float:
        """The relaxed estimate of the symbolic child of ``actions``
        (:func:`tamp.search.estimate.relaxed_sets`, the same number, counted from the
        expanded state's instead of from the whole goal)."""
        return self.estimate(actions, 0.0)

    def estimate(self, actions: Sequence[Action], blend: float) -> float:
        """The first search's estimate of the symbolic child of ``actions``: the relaxed
        one moved ``blend`` of the way to the rounded one
        (:func:`tamp.search.estimate.blended`; ``blend`` = 0 is :meth:`relaxed`)."""
        clamped = self.state.clamped
        new: set[str] = set()
        holding = dict(self.holding)
        for a in actions:
            if isinstance(a, GraspCable):
                holding[a.manipulator] = (a.cable, a.grip)
            elif isinstance(a, ClampCable):
                ref = self.problem.clamp_owner(a.clamp)[1].id
                if ref not in clamped:
                    new.add(ref)
                holding.pop(a.manipulator, None)
            elif isinstance(a, ReleaseManipulator):
                holding.pop(a.manipulator, None)
        left = self._left - sum(self._goal_items.get(r, 0) for r in new)
        serving = self.index.serving
        held = {
            m: 1 if any(r not in clamped and r not in new for r in serving[g]) else -1
            for m, g in holding.items()
        }
        bonus = list(held.values())
        terms = (
            group_terms(self.index.groups, {*clamped, *new}, held)
            if left and self.index.groups
            else []
        )
        relaxed = relaxed_bound(left, bonus, self._arms, bool(holding), terms)
        if not blend:
            return relaxed
        rounded = rounded_bound(left, bonus, self._arms, bool(holding), terms)
        return blended(relaxed, rounded, blend)


def _add(p: tuple[float, ...], d: tuple[float, float, float]) -> tuple[float, float, float]:
    return (p[0] + d[0], p[1] + d[1], p[2] + d[2])
