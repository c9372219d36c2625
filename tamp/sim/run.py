"""Execute a plan in MuJoCo and judge it by the validator's rules (docs/simulation.md).

The validator replays the plan first: its states give the sim its initial shape and the
numbers to put beside the sim's, and its plan-level violations (preconditions, goal,
holding) are copied. A set whose preconditions fail is skipped, as the validator skips it.

A set runs as in docs/format.md: grasps and releases at its start (a grasp moves the
manipulator's mocap body to the sim's pose of the grip and activates that weld), then
every reposition and clamp moves its mocap body from its start to its end pose along
:func:`domain.actions.interpolate_pose` (linear in position and roll, great circle in
tangent), all at once, with the smoothstep profile 3τ² − 2τ³ over the duration the slowest
of them needs at peak speed ``speed`` [m/s] (and 2·speed rad/s in angle). A clamp action
hands the cable from the grasp weld at the grip to the clamp's weld at the reference
point, whose mocap body starts at the sim's pose there: the validator's semantics. Then the
scene settles until the kinetic energy is below ½·M·``settle_speed``², M the cables' mass.
Every step records each interlink's distance, each piece's chord/arc and each cable's
midpoint.
"""

from __future__ import annotations

import logging
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from domain.actions import interpolate_pose, roll_change
from domain.checks import INITIAL, ViolationKind
from domain.model import Manipulator, Problem
from domain.plan import (
    ActionSet,
    ClampCable,
    GraspCable,
    Plan,
    ReleaseManipulator,
    RepositionManipulator,
)
from domain.state import State, interlink_status
from domain.validate import Report, validate_plan
from geometry import Pose
from tamp.sim import DEFAULT_ELEMENTS, DEFAULT_SPEED
from tamp.sim.model import SimModel
from tamp.sim.report import (
    CableRow,
    EventKind,
    LinkRow,
    SetRow,
    SimEvent,
    SimReport,
    SimStatus,
    Trace,
)
from tamp.sim.scene import GRAVITY, TIMESTEP, WeldKind, build_scene

log = logging.getLogger(__name__)

KE_FLOOR = 1e-4
"""A kinetic-energy spike counts only above KE_FLOOR × M·g·L (M the cables' mass, L the
longest cable): the energy of lowering them by 0.01 % of L; a snap-through releases far more."""
TRACE_EVERY = 5
"""Steps between two points of the plotted trace (every step is checked)."""


@dataclass(frozen=True, slots=True)
class SimOptions:
    """Settings of a run; every one is printed with the report."""

    elements: int = DEFAULT_ELEMENTS
    """elements per cable at least (:func:`tamp.sim.layout.cable_layout` cuts each cable)"""
    speed: float = DEFAULT_SPEED
    """peak speed of a boundary-condition motion [m/s]; rotations at 2·speed rad/s"""
    settle_speed: float = 1e-4
    """settled when √(2·KE/M) < settle_speed [m/s]"""
    settle_drag: float = 0.0
    """mass-proportional damping rate [1/s] while settling (none during motions)"""
    settle_min: float = 0.2
    settle_max: float = 40.0
    """[s] of simulated time"""
    stop_at_first: bool = False
    """end the run at the first event (the rest of that set and the later sets not run)"""
    snap_fraction: float = 0.002
    """a midpoint jump of more than this × L in one step is a snap-through"""
    ke_spike: float = 10.0
    """a kinetic energy above ke_spike × its minimum since settling began (and above
    :data:`KE_FLOOR` × M·g·L) is a snap-through"""

    def to_data(self) -> dict[str, float | bool]:
        return {
            "elements": self.elements,
            "speed": self.speed,
            "timestep": TIMESTEP,
            "settle_speed": self.settle_speed,
            "settle_max": self.settle_max,
            "snap_fraction": self.snap_fraction,
            "ke_spike": self.ke_spike,
            "stop_at_first": self.stop_at_first,
        }


SetEndHook = Callable[[int, SimModel], None]


def simulate_plan(
    problem: Problem,
    plan: Plan,
    options: SimOptions | None = None,
    *,
    report: Report | None = None,
    on_set_end: SetEndHook | None = None,
) -> SimReport:
    """Run ``plan`` on ``problem`` in MuJoCo (see the module). ``report`` is the validator's
    report of this plan (computed when None); ``on_set_end(k, sim)`` is called after the
    initial settling (k = −1) and after every set settles (for frames)."""
    opts = options or SimOptions()
    if not (opts.speed > 0 and math.isfinite(opts.speed)):
        raise ValueError(f"speed must be a positive number of m/s, got {opts.speed}")
    t0 = time.perf_counter()
    rep = report if report is not None else validate_plan(problem, plan)
    sim = SimModel(build_scene(problem, opts.elements))
    run = _Run(problem, sim, opts, rep)
    run.initial()
    if on_set_end is not None:
        on_set_end(INITIAL, sim)
    skipped = {v.step for v in rep.violations if v.kind is ViolationKind.PRECONDITION}
    for k, actions in enumerate(plan.action_sets):
        if run.stopped:
            break
        if k in skipped:
            run.skip(k)
            continue
        run.execute(k, actions)
        if on_set_end is not None:
            on_set_end(k, sim)
        if run.diverged or run.stopped:
            break
    events = [e for row in run.rows for e in row.events] + run.plan_events()
    status = SimStatus.INVALID if events else SimStatus.VALID
    return SimReport(
        problem.name,
        status,
        rep.valid,
        tuple(run.rows),
        tuple(events),
        run.trace(),
        {
            **opts.to_data(),
            "cable_elements": {c: lay.elements for c, lay in sim.scene.layouts.items()},
        },
        time.perf_counter() - t0,
    )


@dataclass
class _Probe:
    """What to measure every step: per cable the arc lengths to evaluate, and where the
    interlink ends, piece ends and midpoint are in them."""

    s: dict[str, np.ndarray]
    link_ends: list[tuple[str, int, str, int]]
    pieces: dict[str, list[tuple[int, int, float]]]
    mid: dict[str, int]


@dataclass
class _Run:
    problem: Problem
    sim: SimModel
    opts: SimOptions
    report: Report
    rows: list[SetRow] = field(default_factory=list)
    time: float = 0.0
    holding: dict[str, tuple[str, str]] = field(default_factory=dict)
    clamped: dict[str, float] = field(default_factory=dict)
    mocap_pose: dict[str, Pose] = field(default_factory=dict)
    diverged: bool = False
    stopped: bool = False
    _trace_t: list[float] = field(default_factory=list)
    _trace_r: list[np.ndarray] = field(default_factory=list)
    _starts: list[float] = field(default_factory=list)

    def initial(self) -> None:
        self.mocap_pose = dict(self.sim.scene.mocaps)
        self.sim.set_shapes(self.report.states[0].shapes)
        for w in self.sim.scene.welds:
            if w.kind == WeldKind.SUPPORT:
                self.sim.set_mocap(w.mocap, self.mocap_pose[w.mocap], (w.cable, w.s))
        self.sim.forward()
        self._run_set(INITIAL, "initial state", [])

    def skip(self, k: int) -> None:
        log.info("set %d: preconditions fail in the validator; skipped", k)

    def execute(self, k: int, actions: ActionSet) -> None:
        sim, scene = self.sim, self.sim.scene
        # (mocap body, start, end, whether it drives a weld: only those set the duration; a
        # free manipulator's mocap moves along for the frames)
        motions: list[tuple[str, Pose, Pose, bool]] = []
        for a in actions:
            man = _index(self.problem.manipulators, a.manipulator)
            mocap = f"M{man}"
            if isinstance(a, GraspCable):
                grip = self.problem.cable(a.cable).grip(a.grip)
                pose = sim.pose(a.cable, grip.s)
                self._place(mocap, pose, (a.cable, grip.s))
                sim.set_active(scene.weld(WeldKind.GRASP, a.manipulator, a.grip).name, True)
                self.holding[a.manipulator] = (a.cable, a.grip)
            elif isinstance(a, ReleaseManipulator):
                _, grip_id = self.holding.pop(a.manipulator)
                sim.set_active(scene.weld(WeldKind.GRASP, a.manipulator, grip_id).name, False)
            elif isinstance(a, RepositionManipulator):
                free = a.manipulator not in self.holding
                motions.append((mocap, self.mocap_pose[mocap], a.pose, not free))
            elif isinstance(a, ClampCable):
                _, grip_id = self.holding.pop(a.manipulator)
                sim.set_active(scene.weld(WeldKind.GRASP, a.manipulator, grip_id).name, False)
                _, ref = self.problem.clamp_owner(a.clamp)
                weld = scene.weld(WeldKind.CLAMP, a.clamp)
                start = sim.pose(a.cable, ref.s)
                self._place(weld.mocap, start, (a.cable, ref.s))
                sim.set_active(weld.name, True)
                target = self.problem.clamp(a.clamp).pose
                motions.append((weld.mocap, start, target, True))
                motions.append((mocap, self.mocap_pose[mocap], target, False))
                self.clamped[a.clamp] = ref.s
        from domain.render.gif import action_label

        self._run_set(k, ", ".join(action_label(a) for a in actions), motions)

    def _place(self, mocap: str, pose: Pose, like: tuple[str, float] | None = None) -> None:
        self.mocap_pose[mocap] = pose
        self.sim.set_mocap(mocap, pose, like)

    # --- one set: motion, then settling -----------------------------------------------

    def _run_set(self, k: int, label: str, motions: list[tuple[str, Pose, Pose, bool]]) -> None:
        t_wall, t_cpu = time.perf_counter(), time.process_time()
        sim, opts = self.sim, self.opts
        probe = self._probe()
        duration = max((_duration(a, b, opts.speed) for _, a, b, on in motions if on), default=0.0)
        n_motion = math.ceil(duration / TIMESTEP)
        self._starts.append(self.time)
        # a set of grasps and releases only changes its boundary conditions at once: the
        # cables then move towards their new equilibrium as they settle, which is no snap
        rec = _Recorder(self, probe, k, energy_rule=n_motion > 0)
        for i in range(1, n_motion + 1):
            tau = i / n_motion
            u = tau * tau * (3 - 2 * tau)
            for name, a, b, _ in motions:
                pose = interpolate_pose(a, b, u)
                sim.set_mocap(name, pose)
            sim.step()
            if not rec.record(settling=False) or self._stop(rec):
                break
        for name, _, b, _ in motions:
            self._place(name, b)
        t_settle = self.time
        tol = 0.5 * sim.mass * opts.settle_speed**2
        settled = False
        while not self.diverged and not self.stopped and self.time - t_settle < opts.settle_max:
            sim.step(opts.settle_drag)
            if not rec.record(settling=True) or self._stop(rec):
                break
            if self.time - t_settle >= opts.settle_min and sim.kinetic_energy() < tol:
                settled = True
                break
        if not settled and not self.diverged and not self.stopped:
            rec.events.append(
                SimEvent(
                    EventKind.UNSETTLED,
                    k,
                    (),
                    f"kinetic energy {sim.kinetic_energy():.2e} J still above {tol:.2e} J "
                    f"after {opts.settle_max:g} s",
                    self.time,
                )
            )
        self.rows.append(
            rec.row(
                label,
                t_settle,
                settled,
                (time.perf_counter() - t_wall, time.process_time() - t_cpu),
                n_motion,
            )
        )

    def _stop(self, rec: _Recorder) -> bool:
        self.stopped = self.stopped or (self.opts.stop_at_first and bool(rec.events))
        return self.stopped

    def _probe(self) -> _Probe:
        bcs: dict[str, set[float]] = {
            c.id: {sp.s for sp in c.supports} for c in self.problem.cables
        }
        for clamp, s in self.clamped.items():
            cable, _ = self.problem.clamp_owner(clamp)
            bcs[cable.id].add(s)
        for cable_id, grip_id in self.holding.values():
            bcs[cable_id].add(self.problem.cable(cable_id).grip(grip_id).s)
        lists: dict[str, list[float]] = {c.id: [] for c in self.problem.cables}

        def at(cable: str, s: float) -> int:
            lists[cable].append(s)
            return len(lists[cable]) - 1

        links = []
        for link in self.problem.interlinks:
            a, b = link.ends
            links.append((a.cable, at(a.cable, a.s), b.cable, at(b.cable, b.s)))
        pieces: dict[str, list[tuple[int, int, float]]] = {}
        mid = {}
        for c in self.problem.cables:
            arcs = sorted(bcs[c.id])
            pieces[c.id] = [
                (at(c.id, p), at(c.id, q), q - p) for p, q in zip(arcs[:-1], arcs[1:], strict=True)
            ]
            mid[c.id] = at(c.id, 0.5 * c.length)
        return _Probe({c: np.array(v) for c, v in lists.items()}, links, pieces, mid)

    def plan_events(self) -> list[SimEvent]:
        out = []
        for v in self.report.violations:
            if v.kind in (
                ViolationKind.PRECONDITION,
                ViolationKind.GOAL,
                ViolationKind.HOLDING,
                ViolationKind.REACH,
            ):
                out.append(SimEvent(EventKind.PLAN, v.step, v.ids, v.message))
        return out

    def trace(self) -> Trace:
        ids = [link.id for link in self.problem.interlinks]
        r = np.array(self._trace_r) if self._trace_r else np.zeros((0, len(ids)))
        return Trace(
            tuple(self._trace_t),
            {i: tuple(r[:, j].tolist()) for j, i in enumerate(ids)},
            tuple(self._starts),
        )


class _Recorder:
    """The measurements of one set, step by step."""

    def __init__(self, run: _Run, probe: _Probe, k: int, energy_rule: bool) -> None:
        self.run, self.probe, self.k = run, probe, k
        self.energy_rule = energy_rule
        """whether a kinetic-energy spike while settling counts as a snap-through"""
        p = run.problem
        self.limits = np.array(
            [link.length - p.tolerances.interlink_margin for link in p.interlinks]
        )
        self.max_d = np.zeros(len(self.limits))
        self.max_t = np.zeros(len(self.limits))
        self.end_d = np.zeros(len(self.limits))
        self.max_chord = {c.id: 0.0 for c in p.cables}
        self.end_chord = {c.id: 0.0 for c in p.cables}
        self.events: list[SimEvent] = []
        self._seen: set[tuple[EventKind, str]] = set()
        self._mid_prev: dict[str, np.ndarray] = {}
        self._ke_min = math.inf
        length = max(c.length for c in p.cables)
        self.ke_floor = KE_FLOOR * run.sim.mass * GRAVITY * length
        self._steps = 0

    def _event(
        self, kind: EventKind, key: str, ids: tuple[str, ...], msg: str, **values: float
    ) -> None:
        if (kind, key) in self._seen:
            return
        self._seen.add((kind, key))
        self.events.append(SimEvent(kind, self.k, ids, msg, self.run.time, values))

    def record(self, settling: bool) -> bool:
        """Measure the current step; False when the run diverged."""
        run, sim, probe = self.run, self.run.sim, self.probe
        run.time += TIMESTEP
        self._steps += 1
        pts = {c: sim.points(c, s) for c, s in probe.s.items() if s.size}
        if sim.diverged() or not all(np.all(np.isfinite(v)) for v in pts.values()):
            run.diverged = True
            self._event(EventKind.DIVERGED, "", (), "the simulation diverged (NaN)")
            return False
        p = run.problem
        d = np.array([np.linalg.norm(pts[a][i] - pts[b][j]) for a, i, b, j in probe.link_ends])
        if d.size:
            worse = d > self.max_d
            self.max_d[worse] = d[worse]
            self.max_t[worse] = run.time
            self.end_d = d
            for jj in np.flatnonzero(d >= self.limits):
                j = int(jj)
                link = p.interlinks[j]
                self._event(
                    EventKind.INTERLINK,
                    link.id,
                    (link.id, link.ends[0].cable, link.ends[1].cable),
                    f"interlink {link.id} is taut: {d[j]:.3f} m >= {self.limits[j]:.3f} m",
                    distance=float(d[j]),
                    limit=float(self.limits[j]),
                )
        for c, plist in probe.pieces.items():
            ratio = 0.0
            for i, j, arc in plist:
                r = float(np.linalg.norm(pts[c][j] - pts[c][i])) / arc
                ratio = max(ratio, r)
                if r >= p.tolerances.taut_ratio:
                    self._event(
                        EventKind.TAUT,
                        c,
                        (c,),
                        f"cable {c} is taut: chord/arc {r:.3f} >= {p.tolerances.taut_ratio}",
                        chord_ratio=r,
                    )
            self.max_chord[c] = max(self.max_chord[c], ratio)
            self.end_chord[c] = ratio
            m = pts[c][probe.mid[c]]
            prev = self._mid_prev.get(c)
            jump = float(np.linalg.norm(m - prev)) if prev is not None else 0.0
            length = p.cable(c).length
            if jump > self.run.opts.snap_fraction * length:
                self._event(
                    EventKind.SNAP_THROUGH,
                    c,
                    (c,),
                    f"cable {c}: midpoint jumped {jump:.4f} m in one step (> "
                    f"{self.run.opts.snap_fraction:g} L)",
                    jump=jump,
                )
            self._mid_prev[c] = m
        if settling and self.energy_rule:
            ke = sim.kinetic_energy()
            if ke > self.run.opts.ke_spike * self._ke_min and ke > self.ke_floor:
                self._event(
                    EventKind.SNAP_THROUGH,
                    "ke",
                    (),
                    f"kinetic energy spike while settling: {ke:.3e} J > "
                    f"{self.run.opts.ke_spike:g} x {self._ke_min:.3e} J",
                    energy=ke,
                )
            self._ke_min = min(self._ke_min, ke)
        if self._steps % TRACE_EVERY == 0 and d.size:
            run._trace_t.append(run.time)
            run._trace_r.append(d / self.limits)
        return True

    def row(
        self, label: str, t_settle: float, settled: bool, cost: tuple[float, float], n_motion: int
    ) -> SetRow:
        run, p = self.run, self.run.problem
        state: State = run.report.states[self.k + 1]
        vdist = {st.id: st.distance for st in interlink_status(p, state.shapes)}
        links = tuple(
            LinkRow(
                link.id,
                float(self.limits[j]),
                float(self.max_d[j]),
                float(self.max_t[j]),
                float(self.end_d[j]),
                vdist[link.id],
            )
            for j, link in enumerate(p.interlinks)
        )
        cables = []
        for c in p.cables:
            lay = run.sim.scene.layouts[c.id]
            diff = np.linalg.norm(
                run.sim.centreline(c.id) - state.shapes[c.id].points(lay.node_s), axis=1
            )
            vchord = max(
                (
                    pc.chord / (pc.b - pc.a)
                    for pc in state.shapes[c.id].pieces
                    if pc.end is not None and pc.b > pc.a
                ),
                default=0.0,
            )
            cables.append(
                CableRow(
                    c.id, self.max_chord[c.id], self.end_chord[c.id], vchord, float(diff.max())
                )
            )
        geometric = {
            ViolationKind.TAUT,
            ViolationKind.INTERLINK,
            ViolationKind.NO_EQUILIBRIUM,
            ViolationKind.UNSTABLE,
            ViolationKind.REACH,
        }
        vok = not any(v.step == self.k and v.kind in geometric for v in run.report.violations)
        return SetRow(
            self.k,
            label,
            n_motion * TIMESTEP,
            run.time - t_settle,
            settled,
            cost[0],
            cost[1],
            links,
            tuple(cables),
            tuple(self.events),
            vok,
        )


def _duration(a: Pose, b: Pose, speed: float) -> float:
    """Time [s] of a smoothstep motion from ``a`` to ``b`` at peak speed ``speed`` (the
    smoothstep's peak is 1.5 × its mean)."""
    dist = float(np.linalg.norm(b.position - a.position))
    angle = math.acos(float(np.clip(np.dot(a.tangent, b.tangent), -1.0, 1.0)))
    roll = abs(roll_change(a.roll, b.roll))
    return 1.5 * max(dist / speed, max(angle, roll) / (2 * speed))


def _index(items: tuple[Manipulator, ...], item_id: str) -> int:
    return next(i for i, x in enumerate(items) if x.id == item_id)
