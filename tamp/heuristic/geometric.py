"""Algorithm 5 of the paper, ``ComputeGeometricResolution``: Berenson's control law.

Each repositioning manipulator M holds its cable at grip s_g. The attachments P of the taut
interlinks on that cable are driven towards their partners T on the other cables by

    δM = J⁺ (T − P)                                   (eq. 22)
    J  = [J_1; …; J_P],  J_i = w_i [I₃  J_i,rot]       (eqs. 16, 17, 19)
    w_i = exp(−k |s_g − s_i|)                          (eq. 18, diminishing rigidity)
    J_i,rot = [r_i]ₓᵀ B,  r_i = X(s_i) − X(M)          (eq. 20)

where B = [d₁ d₂] are the manipulator's two bending directors: the paper's T_IM·A maps Euler
rates to the world angular velocity; we use the angular velocity about d₁, d₂ directly and
leave the roll about the tangent alone (for an isotropic rod it only twists). The target of
each point is the point straight above it at ``(1 − BUFFER)·limit`` from T (the paper lifts
the attachments to their partners), so the manipulator moves no further than needed and does
not drag the cable sideways. Each iteration is one small reposition simulated in planner
memory; when every interlink on the moved cables is slack, the whole step (alignment plus
the repositions to the found poses) is simulated from the start and returned if valid.
"""

from __future__ import annotations

import math
from collections.abc import Iterable

import numpy as np

from domain.actions import STEP_ANGLE, STEP_LENGTH, apply_set
from domain.checks import Violation, ViolationKind, describe, state_violations
from domain.plan import RepositionManipulator
from domain.state import InterlinkStatus, State, interlink_status
from geometry import Pose
from geometry.rotations import roll_of_frames
from tamp.heuristic.corresponding import CorrespondingCable
from tamp.heuristic.memory import Attempt, Context, Memory, Step, simulate

BUFFER = 0.1
"""Fraction of an interlink's usable length kept as safety margin by the control law."""


def rigidity_weight(k: float, s_grip: float, s_point: float) -> float:
    """Paper eq. (18): w = exp(−k |s_g − s_p|), 1 at the grip, decaying along the cable."""
    return math.exp(-k * abs(s_grip - s_point))


def jacobian(grip_pose: Pose, points: np.ndarray, weights: np.ndarray) -> np.ndarray:
    """Paper eqs. (16, 17, 19, 20): the diminishing-rigidity Jacobian (3P, 5).

    ``points`` (P, 3) [m] are the attachment positions, ``weights`` (P,) their rigidity
    factors. Columns: translation (x, y, z) [m] and rotation about d₁, d₂ [rad].
    """
    bending = grip_pose.frame[:, :2]
    rows = []
    for p, w in zip(points, weights, strict=True):
        r = p - grip_pose.position
        skew_t = np.array([[0.0, r[2], -r[1]], [-r[2], 0.0, r[0]], [r[1], -r[0], 0.0]])
        rows.append(w * np.hstack([np.eye(3), skew_t @ bending]))
    return np.vstack(rows)


def control_step(jac: np.ndarray, error: np.ndarray) -> np.ndarray:
    """Paper eq. (22): δM = J⁺ e, scaled down to at most STEP_LENGTH / STEP_ANGLE per call."""
    delta = np.linalg.pinv(jac) @ error
    move = float(np.linalg.norm(delta[:3])) / STEP_LENGTH
    turn = float(np.linalg.norm(delta[3:])) / STEP_ANGLE
    return delta / max(1.0, move, turn)


def moved_pose(pose: Pose, delta: np.ndarray) -> Pose:
    """``pose`` translated by δ[:3] and rotated about its directors d₁, d₂ by δ[3:5]."""
    omega = pose.frame[:, :2] @ delta[3:5]
    angle = float(np.linalg.norm(omega))
    frame = pose.frame
    if angle > 1e-12:
        axis = omega / angle
        k = np.array([[0.0, -axis[2], axis[1]], [axis[2], 0.0, -axis[0]], [-axis[1], axis[0], 0]])
        rot = np.eye(3) + math.sin(angle) * k + (1 - math.cos(angle)) * (k @ k)
        frame = rot @ frame
    roll = float(roll_of_frames(frame[None])[0])
    return Pose(pose.position + delta[:3], frame[:, 2], roll)


def lift_target(p: np.ndarray, t: np.ndarray, goal: float) -> np.ndarray:
    """The target (3,) [m] of attachment ``p`` whose partner is at ``t``: ``p`` lifted
    straight up until it is ``goal`` m from ``t`` ("lifted to the points on the cables at the
    other end", §V-C); if no vertical lift gets that close, ``p`` lifted to the height of
    ``t`` and moved horizontally towards it until ``goal`` m away. A point already within
    ``goal`` is its own target."""
    d = t - p
    dist = float(np.linalg.norm(d))
    if dist <= goal:
        return p
    horizontal = float(np.hypot(d[0], d[1]))
    if horizontal < goal:
        # stop on p's side of t: below t when t is above, above t when t is below
        rise = d[2] - math.copysign(math.sqrt(goal**2 - horizontal**2), d[2])
        return p + np.array([0.0, 0.0, rise])
    toward = np.array([d[0], d[1], 0.0]) * (1.0 - goal / horizontal)
    return p + toward + np.array([0.0, 0.0, d[2]])


def compute_geometric_resolution(
    ctx: Context, memory: Memory, step: Step, movers: Iterable[CorrespondingCable]
) -> Attempt:
    """Paper Algorithm 5: find reposition poses for the manipulators of ``movers`` (each
    holding, or grasped in ``step``, its cable) that make every interlink on their cables
    slack once ``step`` is applied to ``memory``.

    Returns an :class:`Attempt` whose memory ends with the step, the repositions added to
    its move set; or None with the reason after at most ``config.max_iterations``
    iterations (Alg. 5 lines 11–12).
    """
    problem = ctx.problem
    movers = tuple(movers)
    cables = ", ".join(cc.cable for cc in movers)
    start = simulate(ctx, memory, step.sets())
    if start.memory is None:
        return Attempt(None, f"repositioning {cables}: {describe(start.violations)}")
    chain = start.memory.state
    tracked = {cc.manipulator: set(cc.links) for cc in movers}
    k = ctx.config.rigidity
    n_iter = ctx.config.max_iterations
    for it in range(1, n_iter + 1):
        if ctx.out_of_time():
            return Attempt(None, ctx.time_reason())
        ctx.counters.control_iterations += 1
        status = {st.id: st for st in interlink_status(problem, chain.shapes)}
        pressing = _pressing(ctx, chain, movers, status, 0.5 * BUFFER)
        if not pressing and not _cable_faults(ctx, chain, movers):
            final_step = step.plus(
                moves=[
                    RepositionManipulator(cc.manipulator, chain.manipulators[cc.manipulator].pose)
                    for cc in movers
                ]
            )
            final = simulate(ctx, memory, final_step.sets())
            if final.ok and final.memory is not None:
                where = ", ".join(
                    f"{a.manipulator} to {_fmt(a.pose.position)}"
                    for a in final_step.moves
                    if isinstance(a, RepositionManipulator)
                )
                ctx.note(
                    f"repositioning {cables}: interlinks slack after {it} iteration(s) ({where})"
                )
                return Attempt(final.memory)
            if final.memory is None:
                return Attempt(None, f"repositioning {cables}: {describe(final.violations)}")
            chain = final.memory.state
            status = {st.id: st for st in interlink_status(problem, chain.shapes)}
        actions = []
        for cc in movers:
            ms = chain.manipulators[cc.manipulator]
            assert ms.holding is not None
            s_grip = problem.cable(cc.cable).grip(ms.holding[1]).s
            near = _pressing(ctx, chain, (cc,), status, BUFFER)
            tracked[cc.manipulator] |= near
            points, targets, weights = [], [], []
            for link_id in sorted(tracked[cc.manipulator] & near):
                link = problem.interlink(link_id)
                here, there = link.end_on(cc.cable), link.other(cc.cable)
                p = chain.shapes[cc.cable].point(here.s)
                t = chain.shapes[there.cable].point(there.s)
                points.append(p)
                targets.append(lift_target(p, t, (1 - BUFFER) * status[link_id].limit))
                weights.append(rigidity_weight(k, s_grip, here.s))
            if not points:
                continue
            jac = jacobian(ms.pose, np.array(points), np.array(weights))
            error = (np.array(targets) - np.array(points)).reshape(-1)
            delta = control_step(jac, error)
            actions.append((cc.manipulator, ms.pose, delta))
        if not actions:
            break
        advanced = _advance(ctx, chain, actions)
        if advanced is None:
            return Attempt(None, f"repositioning {cables}: the moved cable goes taut")
        chain = advanced
    status = {st.id: st for st in interlink_status(problem, chain.shapes)}
    left = _pressing(ctx, chain, movers, status, 0.0)
    detail = ", ".join(sorted(left)) or describe(_cable_faults(ctx, chain, movers))
    why = f"{detail} still taut" if detail else "no interlink reached the control law's slack"
    return Attempt(None, f"repositioning {cables} failed after {n_iter} iterations ({why})")


def _advance(
    ctx: Context, chain: State, actions: list[tuple[str, Pose, np.ndarray]]
) -> State | None:
    """One control step in memory (Alg. 5 line 10), halving it while a moved cable goes taut.
    Returns the new state, or None when even a small step makes the cable taut."""
    scale = 1.0
    for _ in range(4):
        sets = tuple(
            RepositionManipulator(m, _reachable(ctx, m, moved_pose(pose, scale * delta)))
            for m, pose, delta in actions
        )
        out = apply_set(ctx.problem, ctx.mech, chain, sets, 0)
        if out.state is None:
            return None
        cables = set()
        for m, _, _ in actions:
            holding = out.state.manipulators[m].holding
            if holding is not None:
                cables.add(holding[0])
        faults = [
            v
            for v in state_violations(ctx.problem, out.state)
            if v.kind is not ViolationKind.INTERLINK and set(v.ids) & cables
        ]
        if not faults:
            return out.state
        scale *= 0.5
    return None


def _reachable(ctx: Context, manipulator: str, pose: Pose) -> Pose:
    """``pose`` pulled back into the manipulator's reach ball if it lies outside."""
    reach = ctx.problem.manipulator(manipulator).reach
    if reach is None or reach.contains(pose.position):
        return pose
    center = np.asarray(reach.center)
    offset = pose.position - center
    inside = center + offset * (reach.radius * (1 - 1e-6) / float(np.linalg.norm(offset)))
    return Pose(inside, pose.tangent, pose.roll)


def _pressing(
    ctx: Context,
    chain: State,
    movers: Iterable[CorrespondingCable],
    status: dict[str, InterlinkStatus],
    margin: float,
) -> set[str]:
    """Interlinks on the movers' cables closer than ``margin``·limit to taut."""
    out = set()
    for cc in movers:
        for link in ctx.problem.interlinks_of(cc.cable):
            st = status[link.id]
            if st.distance >= (1 - margin) * st.limit:
                out.add(link.id)
    return out


def _cable_faults(
    ctx: Context, chain: State, movers: Iterable[CorrespondingCable]
) -> list[Violation]:
    """Violations other than interlinks (taut segment, instability, reach) on the movers."""
    cables = {cc.cable for cc in movers}
    return [
        v
        for v in state_violations(ctx.problem, chain)
        if v.kind is not ViolationKind.INTERLINK and set(v.ids) & cables
    ]


def _fmt(position: np.ndarray) -> str:
    return "[" + ", ".join(f"{float(x):.2f}" for x in position) + "]"
