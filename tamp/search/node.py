"""Search nodes: a system state, the action set that reached it, and its discrete key."""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass

from domain.model import Problem
from domain.plan import ActionSet
from domain.state import State
from geometry import Pose

Key = tuple[frozenset[str], tuple[tuple[object, ...], ...]]
"""(clamped references, ((manipulator, grip, rounded position, rounded tangent), …))."""


@dataclass(frozen=True, slots=True, eq=False)
class Node:
    """A state reached by the search.

    ``actions`` is the set that led here from ``parent`` (None at the root); ``g`` the sets
    so far, ``n_actions`` the primitive actions so far, ``h`` the admissible estimate of the
    sets left (:mod:`tamp.search.estimate`); ``reps`` maps each holding manipulator to the
    repositions of its current grasp; ``id`` is unique within one search.
    """

    id: int
    state: State
    parent: Node | None
    actions: ActionSet | None
    g: int
    n_actions: int
    h: int
    key: Key
    reps: tuple[tuple[str, int], ...] = ()

    def sets(self) -> tuple[ActionSet, ...]:
        """The action sets from the root to this node, in order."""
        out = []
        node: Node | None = self
        while node is not None and node.actions is not None:
            out.append(node.actions)
            node = node.parent
        return tuple(reversed(out))

    def path(self) -> list[Node]:
        """The nodes from the root to this one."""
        out = []
        node: Node | None = self
        while node is not None:
            out.append(node)
            node = node.parent
        return out[::-1]

    def repositions(self, manipulator: str) -> int:
        """Repositions of ``manipulator``'s current grasp (0 when free or never moved)."""
        return dict(self.reps).get(manipulator, 0)


def pose_key(pose: Pose, resolution: float) -> tuple[int, ...]:
    """``pose`` rounded: position to ``resolution`` m, tangent to 0.05."""
    pos = tuple(int(round(float(x) / resolution)) for x in pose.position)
    tan = tuple(int(round(float(x) / 0.05)) for x in pose.tangent)
    return (*pos, *tan)


def state_key(
    problem: Problem,
    clamped: Iterable[str],
    holding: Mapping[str, tuple[str, str]],
    poses: Mapping[str, Pose],
    resolution: float,
    reach: Mapping[str, str] | None = None,
    rounded: Callable[[Pose], tuple[int, ...]] | None = None,
) -> Key:
    """The duplicate-detection key of a state: its clamped references, and for each holding
    manipulator its grip and rounded pose. Free manipulators' poses and the cables' shapes
    are left out (shapes follow from the boundary conditions the key names), and
    manipulators are named by their reach, so swapping two interchangeable ones is the
    same state. ``reach``: manipulator id → repr of its reach, when already tabled;
    ``rounded``: :func:`pose_key` at ``resolution``, when memoised by the caller."""

    def name(m: str) -> str:
        return reach[m] if reach is not None else repr(problem.manipulator(m).reach)

    if rounded is None:
        rounded = lambda p: pose_key(p, resolution)  # noqa: E731
    holds = tuple(sorted((name(m), holding[m][1], rounded(poses[m])) for m in holding))
    return frozenset(clamped), holds
