"""A compiled scene: the MuJoCo model and data, and the cable's points, poses and shapes in
the project's terms (arc lengths, :class:`~geometry.Pose`)."""

from __future__ import annotations

from typing import Any

import numpy as np

from domain.shapes import CableShape
from geometry import Pose
from geometry.rotations import Array, quats_from_frames, roll_of_frames
from tamp.sim import require_mujoco
from tamp.sim.layout import CableLayout, element_names
from tamp.sim.scene import Scene, body_quaternion


class SimModel:
    """``scene`` compiled: :attr:`model`, :attr:`data` and look-ups by cable and arc length.

    Not picklable (MuJoCo objects); a run builds its own from the problem.
    """

    def __init__(self, scene: Scene) -> None:
        mj = require_mujoco()
        self.mj: Any = mj
        self.scene = scene
        self.model: Any = mj.MjModel.from_xml_string(scene.xml)
        m = self.model
        self.bodies: dict[str, np.ndarray] = {}
        for cable_id, lay in scene.layouts.items():
            ids = np.array([m.body(name).id for name in element_names(lay)])
            self.bodies[cable_id] = ids
            # the overhanging halves of the end elements carry no cable: half the mass, its
            # centre inside the cable
            for first, span in zip(lay.first_nodes, lay.spans, strict=True):
                ends = ((ids[first], 0.75 * span.ds), (ids[first + span.elements], 0.25 * span.ds))
                for b, x in ends:
                    m.body_mass[b] *= 0.5
                    m.body_inertia[b] *= 0.5
                    m.body_ipos[b] = (x, 0.0, 0.0)
        self.data: Any = mj.MjData(m)
        mj.mj_setConst(m, self.data)
        self.mocap = {name: int(m.body_mocapid[m.body(name).id]) for name in scene.mocaps}
        self.eq = {w.name: m.equality(w.name).id for w in scene.welds}
        self._mv = np.zeros(m.nv)
        self.mass = float(sum(m.body_mass[ids].sum() for ids in self.bodies.values()))

    # --- reading the cables -------------------------------------------------------------

    def points(self, cable: str, s: Array | float) -> Array:
        """Positions (n, 3) [m] of ``cable`` at arc lengths ``s``."""
        lay = self.scene.layouts[cable]
        k, offset = lay.locate(s)
        b = self.bodies[cable][k]
        d = self.data
        axes = d.xmat[b].reshape(-1, 3, 3)[:, :, 0]
        return np.asarray(d.xpos[b] + axes * offset[:, None])

    def centreline(self, cable: str) -> Array:
        """Positions (N + 1, 3) at the element centres s = k·ds."""
        return self.points(cable, self.scene.layouts[cable].node_s)

    def pose(self, cable: str, s: float) -> Pose:
        """The pose of ``cable`` at ``s``: the element's axes are (t, d1, d2)."""
        k, _ = self.scene.layouts[cable].locate(s)
        b = int(self.bodies[cable][k[0]])
        r = self.data.xmat[b].reshape(3, 3)
        frame = np.column_stack([r[:, 1], r[:, 2], r[:, 0]])
        return Pose(self.points(cable, s)[0], r[:, 0], float(roll_of_frames(frame)))

    def diverged(self) -> bool:
        """MuJoCo met NaN or a huge acceleration (it resets the state when it does)."""
        return int(self.data.warning[self.mj.mjtWarning.mjWARN_BADQACC].number) > 0

    def kinetic_energy(self) -> float:
        return float(self.data.energy[1])

    # --- driving it ---------------------------------------------------------------------

    def set_mocap(self, name: str, pose: Pose, like: tuple[str, float] | None = None) -> None:
        """Move mocap body ``name`` to ``pose``. The quaternion keeps the sign of the one it
        had, or, with ``like`` = (cable, s), takes the sign of that element's: a weld's
        orientation error is the vector part of a quaternion product, which pushes the wrong
        way when the two quaternions lie in opposite hemispheres."""
        i = self.mocap[name]
        q = body_quaternion(pose)
        if like is not None:
            k, _ = self.scene.layouts[like[0]].locate(like[1])
            ref = self.data.xquat[int(self.bodies[like[0]][k[0]])]
        else:
            ref = self.data.mocap_quat[i]
        self.data.mocap_pos[i] = pose.position
        self.data.mocap_quat[i] = -q if float(np.dot(q, ref)) < 0 else q

    def set_active(self, weld: str, active: bool) -> None:
        self.data.eq_active[self.eq[weld]] = 1 if active else 0

    def step(self, drag: float = 0.0) -> None:
        """One integration step; ``drag`` > 0 [1/s] adds the mass-proportional damping force
        −drag·M(q)·q̇ (every body's velocity damped at the rate ``drag``, rotations too),
        explicit, which never moves an equilibrium (it vanishes at rest)."""
        d = self.data
        if drag > 0.0:
            self.mj.mj_mulM(self.model, d, self._mv, d.qvel)
            d.qfrc_applied[:] = -drag * self._mv
        self.mj.mj_step(self.model, d)
        if drag > 0.0:
            d.qfrc_applied[:] = 0.0

    def forward(self) -> None:
        self.mj.mj_forward(self.model, self.data)

    def set_shapes(self, shapes: dict[str, CableShape]) -> None:
        """Put every cable in the project's shape (element axes along the chords between
        the element ends, d1 from the project's frame at the centre) at rest."""
        m, d = self.model, self.data
        for cable, lay in self.scene.layouts.items():
            quats = _element_quats(shapes[cable], lay)
            ids = self.bodies[cable]
            for first, span in zip(lay.first_nodes, lay.spans, strict=True):
                centre0 = shapes[cable].point(span.start)
                adr = m.jnt_qposadr[m.body_jntadr[ids[first]]]
                d.qpos[adr : adr + 3] = centre0 - 0.5 * span.ds * _axis(quats[first])
                d.qpos[adr + 3 : adr + 7] = quats[first]
                for k in range(first + 1, first + span.elements + 1):
                    adr = m.jnt_qposadr[m.body_jntadr[ids[k]]]
                    d.qpos[adr : adr + 4] = _relative(quats[k - 1], quats[k], m.body_quat[ids[k]])
        d.qvel[:] = 0.0
        self.forward()


def _element_quats(shape: CableShape, lay: CableLayout) -> Array:
    """Body quaternions (N + 1, 4) of the elements of ``lay`` in ``shape``."""
    centres, ds = lay.node_s, lay.node_ds
    lo = np.clip(centres - 0.5 * ds, 0.0, lay.length)
    hi = np.clip(centres + 0.5 * ds, 0.0, lay.length)
    chords = shape.points(hi) - shape.points(lo)
    x = chords / np.linalg.norm(chords, axis=1, keepdims=True)
    d1 = np.array([shape.pose(float(s)).frame[:, 0] for s in centres])
    y = d1 - np.sum(d1 * x, axis=1, keepdims=True) * x
    y /= np.linalg.norm(y, axis=1, keepdims=True)
    z = np.cross(x, y)
    return quats_from_frames(np.stack([x, y, z], axis=2))


def _axis(q: Array) -> Array:
    w, x, y, z = q
    return np.array([1 - 2 * (y * y + z * z), 2 * (x * y + w * z), 2 * (x * z - w * y)])


def _qmul(p: Array, q: Array) -> Array:
    pw, px, py, pz = p
    qw, qx, qy, qz = q
    return np.array(
        [
            pw * qw - px * qx - py * qy - pz * qz,
            pw * qx + px * qw + py * qz - pz * qy,
            pw * qy - px * qz + py * qw + pz * qx,
            pw * qz + px * qy - py * qx + pz * qw,
        ]
    )


def _conj(q: Array) -> Array:
    return q * np.array([1.0, -1.0, -1.0, -1.0])


def _relative(parent: Array, child: Array, body_quat: Array) -> Array:
    """The ball joint's quaternion: child = parent · body_quat · joint."""
    return _qmul(_conj(_qmul(parent, body_quat)), child)
