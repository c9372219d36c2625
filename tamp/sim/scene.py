"""The MuJoCo scene of a problem, as MJCF text (docs/simulation.md).

MJCF text rather than ``mujoco.MjSpec``: the cable composite and its elasticity plugin are
MJCF macros first (expanded by the XML compiler), the text is the same on every MuJoCo 3.x
release, and ``simulate -o DIR`` writes it as ``scene.xml``, which a MuJoCo user opens in
MuJoCo's own viewer to look at the scene the verdict came from.

Every cable is cut into spans at its interior supports, each a ``cable`` composite
(:mod:`tamp.sim.layout`: how many elements, and where). Bending and twist go through the
plugin with E = EI / (π r⁴/4) and G = GJ / (π r⁴/2) of a cylinder of the stated
:data:`RADIUS`, which the plugin turns back into EI and GJ exactly; density
ρ = w / (g π r²). The composite is built straight and flat (``flat``: no rest curvature);
the run puts it in the project's initial shape before it starts.

Boundary conditions are weld equalities between a mocap body (the pose of the boundary
condition: origin at the cable point, axes tangent, d1, d2) and the element at its arc
length, anchored at the point: one always-active weld per support, one per clamp (active
from its clamp action on), one per (manipulator, grip point) pair (active while that
manipulator holds that grip). Contacts are off: the project's model has none, and
interlinks are only measured.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from domain.model import Cable, Problem
from domain.render.scene import cable_color
from geometry import Pose
from geometry.rotations import Array, quats_from_frames
from tamp.sim import DEFAULT_ELEMENTS
from tamp.sim.layout import CableLayout, Span, cable_layout, element_names

RADIUS = 0.01
"""Cross-section radius [m] through which EI and GJ become the plugin's moduli; it sets
only the elements' rotational inertia, never the statics."""
GRAVITY = 9.81
"""[m/s²], along −z (docs/format.md: weight = mass per metre × 9.81)."""
TIMESTEP = 0.004
"""Integration step [s]: implicitfast (joint damping implicit), PGS for the welds (the same
settled shapes as Newton to 1e-10 m, half the time: Newton factorises a dense Hessian
because every weld closes a loop through its chain)."""
SOLVER_ITERATIONS = 1000
SOLVER_TOLERANCE = 1e-12
"""PGS to convergence, and not warm-started (``warmstart="disable"``): with MuJoCo's
default 100 iterations, or warm-started from the last step's forces, the welds' residual
forces fed energy into cables nothing else moved (``paper_3x2``: kinetic energy growing
from 1e-8 to 2e-5 J over sets 9–13 as welds were added, at pieces untouched since set 1,
sets that never settled); Newton settles as this does at twice the cost."""
DAMPING_TIME = 0.05
"""Joint damping = DAMPING_TIME × k, with k = max(EI, GJ)/ds the joint's spring [N·m/rad]."""
ARMATURE_STEPS = 4.0
"""Joint armature = k·(ARMATURE_STEPS·dt)²: the stiffest joint mode takes ARMATURE_STEPS
steps per radian at least, so the explicit plugin forces stay stable on light cables.
Armature is inertia: it changes the dynamics, never the equilibrium."""
WELD_SOLREF = "0.01 1"
WELD_SOLIMP = "0.9999 0.9999 0.001"
"""Stiff welds: with the default impedance the rotational part of a weld on a light element
gives way by tens of degrees under a heavy cable's clamp moment."""
WELD_TORQUESCALE = 10.0
FRAME_SIZE = (800, 600)
"""Offscreen frame size [px] (``simulate -o DIR``)."""


class WeldKind:
    """What a weld stands for (the boundary-condition kinds of :mod:`domain.shapes`)."""

    SUPPORT = "support"
    CLAMP = "clamp"
    GRASP = "grasp"


@dataclass(frozen=True, slots=True)
class Weld:
    """One weld equality: ``mocap`` body to the element of ``cable`` at arc length ``s``."""

    name: str
    kind: str
    mocap: str
    cable: str
    s: float
    owner: str
    grip: str = ""
    before: bool = False
    """holds the last element of the span that ends at ``s`` (a support between two spans
    has a weld on each side), not the element :meth:`CableLayout.locate` gives"""


@dataclass(frozen=True, slots=True)
class Scene:
    """The MJCF text of a problem and the names in it."""

    problem: Problem
    xml: str
    layouts: dict[str, CableLayout]
    welds: tuple[Weld, ...]
    mocaps: dict[str, Pose]
    """mocap body name → its initial pose."""

    def weld(self, kind: str, owner: str, grip: str = "") -> Weld:
        for w in self.welds:
            if w.kind == kind and w.owner == owner and w.grip == grip:
                return w
        raise KeyError((kind, owner, grip))


def body_quaternion(pose: Pose) -> Array:
    """The MuJoCo quaternion (w, x, y, z) of a body whose axes are (t, d1, d2) of ``pose``."""
    frame = pose.frame
    return np.reshape(
        quats_from_frames(np.column_stack([frame[:, 2], frame[:, 0], frame[:, 1]])), 4
    )


def _vec(values: Array | tuple[float, ...]) -> str:
    return " ".join(f"{float(v):.12g}" for v in values)


def support_mocap(cable_index: int, j: int) -> str:
    return f"S{cable_index}_{j}"


def build_scene(problem: Problem, elements: int = DEFAULT_ELEMENTS) -> Scene:
    """The scene of ``problem`` with at least ``elements`` (≥ 2) elements per cable
    (:func:`tamp.sim.layout.cable_layout` cuts each one)."""
    if elements < 2:
        raise ValueError(f"elements must be >= 2, got {elements}")
    layouts: dict[str, CableLayout] = {}
    welds: list[Weld] = []
    mocaps: dict[str, Pose] = {}
    bodies: list[str] = []
    for i, cable in enumerate(problem.cables):
        lay = cable_layout(cable, f"C{i}", elements)
        layouts[cable.id] = lay
        color = cable_color(problem, cable.id)
        bodies += [_composite(span, cable, color) for span in lay.spans]
        for j, sp in enumerate(cable.supports):
            name = support_mocap(i, j)
            mocaps[name] = sp.pose
            welds.append(Weld(f"w{name}", WeldKind.SUPPORT, name, cable.id, sp.s, str(j)))
            if any(abs(span.start - sp.s) < 1e-9 for span in lay.spans[1:]):
                welds.append(
                    Weld(f"w{name}b", WeldKind.SUPPORT, name, cable.id, sp.s, str(j), before=True)
                )
        for ref in cable.reference_points:
            k = next(n for n, c in enumerate(problem.clamps) if c.id == ref.clamp)
            name = f"K{k}"
            mocaps[name] = problem.clamp(ref.clamp).pose
            welds.append(Weld(f"w{name}", WeldKind.CLAMP, name, cable.id, ref.s, ref.clamp))
    for n, man in enumerate(problem.manipulators):
        name = f"M{n}"
        mocaps[name] = man.pose
        for i, cable in enumerate(problem.cables):
            for g, grip in enumerate(cable.grip_points):
                welds.append(
                    Weld(
                        f"w{name}_{i}_{g}", WeldKind.GRASP, name, cable.id, grip.s, man.id, grip.id
                    )
                )
    mocap_xml = [
        f'<body name="{name}" mocap="true" pos="{_vec(p.position)}" '
        f'quat="{_vec(body_quaternion(p))}"><geom type="box" size=".03 .03 .03" '
        f'contype="0" conaffinity="0" rgba="{_MARKER[name[0]]}"/></body>'
        for name, p in mocaps.items()
    ]
    weld_xml = []
    names = {c: element_names(lay) for c, lay in layouts.items()}
    for w in welds:
        lay = layouts[w.cable]
        index, offset = lay.locate(w.s)
        k, at = int(index[0]), float(offset[0])
        if w.before:
            k, at = k - 1, 0.5 * float(lay.node_ds[k - 1])
        body = names[w.cable][k]
        active = "true" if w.kind == WeldKind.SUPPORT else "false"
        weld_xml.append(
            f'<weld name="{w.name}" body1="{w.mocap}" body2="{body}" '
            f'relpose="0 0 0 1 0 0 0" anchor="{at:.12g} 0 0" active="{active}" '
            f'solref="{WELD_SOLREF}" solimp="{WELD_SOLIMP}" torquescale="{WELD_TORQUESCALE:g}"/>'
        )
    xml = "\n".join(
        [
            f'<mujoco model="{_safe(problem.name)}">',
            '  <extension><plugin plugin="mujoco.elasticity.cable"/></extension>',
            f'  <option timestep="{TIMESTEP}" integrator="implicitfast" solver="PGS" '
            f'iterations="{SOLVER_ITERATIONS}" tolerance="{SOLVER_TOLERANCE:g}" '
            f'gravity="0 0 {-GRAVITY}">',
            '    <flag contact="disable" energy="enable" warmstart="disable"/>',
            "  </option>",
            f'  <visual><global offwidth="{FRAME_SIZE[0]}" offheight="{FRAME_SIZE[1]}"/>'
            '<headlight ambient=".5 .5 .5" diffuse=".6 .6 .6"/></visual>',
            '  <asset><texture type="skybox" builtin="gradient" rgb1="1 1 1" rgb2=".75 .85 1" '
            'width="64" height="64"/></asset>',
            "  <worldbody>",
            *(f"    {b}" for b in mocap_xml),
            *bodies,
            "  </worldbody>",
            "  <equality>",
            *(f"    {w}" for w in weld_xml),
            "  </equality>",
            "</mujoco>",
            "",
        ]
    )
    return Scene(problem, xml, layouts, tuple(welds), mocaps)


def joint_constants(ei: float, gj: float, ds: float) -> tuple[float, float]:
    """(damping [N·m·s/rad], armature [kg·m²]) of a cable's ball joints (see the module)."""
    k = max(ei, gj) / ds
    return DAMPING_TIME * k, k * (ARMATURE_STEPS * TIMESTEP) ** 2


def _composite(lay: Span, cable: Cable, color: str) -> str:
    ei, gj, weight, r = cable.bending_stiffness, cable.torsional_stiffness, cable.weight, RADIUS
    bend = ei / (math.pi * r**4 / 4)
    twist = gj / (math.pi * r**4 / 2)
    # a weightless cable still needs mass to move: a thousandth of a light harness's
    rho = max(weight, 1e-3) / (GRAVITY * math.pi * r**2)
    damping, armature = joint_constants(ei, gj, lay.ds)
    return "\n".join(
        [
            f'    <composite prefix="{lay.prefix}" type="cable" curve="s" '
            f'count="{lay.elements + 2} 1 1" size="{lay.length + lay.ds:.12g}" '
            f'offset="{lay.start - 0.5 * lay.ds:.12g} 0 0" initial="free">',
            '      <plugin plugin="mujoco.elasticity.cable">',
            f'        <config key="twist" value="{twist:.12g}"/>',
            f'        <config key="bend" value="{bend:.12g}"/>',
            '        <config key="flat" value="true"/>',
            "      </plugin>",
            f'      <joint kind="main" damping="{damping:.6g}" armature="{armature:.6g}"/>',
            f'      <geom type="cylinder" size="{r}" density="{rho:.12g}" rgba="{_rgba(color)}"/>',
            "    </composite>",
        ]
    )


_MARKER = {"S": ".1 .1 .1 1", "K": ".5 .5 .5 .6", "M": ".9 .6 .1 .8"}
"""Colours of the mocap bodies in frames: supports, clamps, manipulators."""


def _rgba(color: str) -> str:
    """``#rrggbb`` → MJCF ``r g b 1``."""
    h = color.lstrip("#")
    if len(h) != 6:
        return ".8 .3 .1 1"
    return " ".join(f"{int(h[i : i + 2], 16) / 255:.3f}" for i in (0, 2, 4)) + " 1"


def _safe(text: str) -> str:
    return "".join(ch if ch.isalnum() or ch in "-_." else "_" for ch in text)
