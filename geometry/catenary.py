"""Cold start of heavy planar segments: the catenary with clamp boundary layers (issue 21).

A heavy cable (``Π = wL³/EI`` large) is a chain away from its clamps: with bending
neglected the planar equilibrium of unit length through the origin and the chord
``(Δx, Δz)`` is the catenary, whose tangent angle is ``θ(s) = atan((s − s₀)/a)`` in arc
length (``s₀`` the lowest point, ``a`` the ratio of the horizontal tension to the weight),
with ``2a·sinh(Δx/2a) = √(1 − Δz²)`` and ``s₀ = a·sinh(x₀/a)``,
``x₀ = Δx/2 − a·atanh(Δz)``. The end force is the chain's: the multipliers of the planar
end constraint are ``λ = (−Π a, Π (s₀ − 1))`` (:func:`geometry.planar.solve_planar_segment`
minimises ``E + λ·c``).

Bending matters in the boundary layers of width ``ℓ = T^(-1/2)`` (``T`` the tension there,
``Π·√(a² + s²)``) at the clamps, where the angle goes from the clamp angle to the chain's:
the guess adds ``δθ·exp(−s/ℓ)`` at each end (the linearised layer). The layers move the end
of the curve by about ``ℓ·δθ``; the catenary is refitted to the chord corrected by that
miss (:data:`FIT_ROUNDS` times). On the heavy bench cases of ``bench/shape.py`` (w L³/EI
100–1000) Newton then takes 4 iterations where it takes 5 from the Bézier curve of
:mod:`geometry.guess` (the multipliers do most of it), and the guess is a few numpy
operations where the Bézier curve's compiled length search is the largest function a cold
planar solve calls.
"""

from __future__ import annotations

import math
from functools import lru_cache, partial

import casadi as ca
import numpy as np

from geometry.canonical import Canonical
from geometry.compiled import CompiledFunction
from geometry.mesh import Mesh
from geometry.rotations import Array
from geometry.transfer import PlanarAngles

HEAVY_GRAVITY_NUMBER = 100.0
"""Smallest ``Π`` whose cold planar solve starts from the catenary (below it, the Bézier
curve of :mod:`geometry.guess`)."""
MIN_SPAN = 0.2
"""Smallest horizontal chord (units of L) with a catenary guess: a nearly vertical chord
hangs as a folded chain, which the catenary (``a → 0``) does not describe."""
MAX_LAYER_TURN = 0.75 * math.pi
"""Largest turn [rad] of a boundary layer (clamp angle against the chain's end angle) with
a catenary guess: beyond it the layer may wind either way, and which equilibrium Newton
reaches would depend on the guess (the Bézier curve's is kept)."""
FIT_ROUNDS = 1
"""Refits of the catenary to the chord corrected by the boundary layers' miss."""
_MAX_ROOT_STEPS = 60


def catenary_parameter(span: float, rise: float) -> float:
    """``a > 0`` with ``2a·sinh(span/2a) = √(1 − rise²)`` (``span > 0``, ``span² + rise² <
    1``): Newton on ``u = span/2a`` for ``sinh(u)/u = r``, which is convex in ``u``, from
    above the root (monotone)."""
    r = math.sqrt(1.0 - rise * rise) / span
    # near the root: of 1 + u²/6 = r (nearly taut), of e^u/2u = r (slack); a start below
    # the root costs one step (it lands above)
    u = math.sqrt(6.0 * (r - 1.0)) if r < 3.0 else math.log(2.0 * r * math.log(2.0 * r))
    u = max(u, 1e-8)
    for _ in range(_MAX_ROOT_STEPS):
        f = math.sinh(u) / u - r
        slope = (u * math.cosh(u) - math.sinh(u)) / (u * u)
        nxt = u - f / slope if slope > 0.0 else 0.5 * u
        if not nxt > 0.0:
            nxt = 0.5 * u
        if abs(nxt - u) <= 1e-14 * u:
            u = nxt
            break
        u = nxt
    return span / (2.0 * u)


def _layers(
    th0: float, th1: float, span: float, rise: float, pi_g: float
) -> tuple[float, float, Array] | None:
    """The layered catenary to the chord ``(span, rise)``: its ``a``, lowest point ``s₀``
    and the parameters ``(s₀, 1/a, δθ₀, −1/ℓ₀, δθ₁, 1/ℓ₁)`` of :func:`_layers_graph`; None
    when a boundary layer turns by more than :data:`MAX_LAYER_TURN`."""
    a = catenary_parameter(span, rise)
    low = a * math.sinh((0.5 * span - a * math.atanh(rise)) / a)
    jump0 = math.remainder(th0 - math.atan(-low / a), 2.0 * math.pi)
    jump1 = math.remainder(th1 - math.atan((1.0 - low) / a), 2.0 * math.pi)
    if max(abs(jump0), abs(jump1)) > MAX_LAYER_TURN:
        return None
    # the layers' widths T^-½, T = Π·√(a² + (s − s₀)²) the chain's tension at each end
    rate0, rate1 = math.sqrt(pi_g * math.hypot(a, low)), math.sqrt(pi_g * math.hypot(a, 1.0 - low))
    return a, low, np.array((low, 1.0 / a, jump0, -rate0, jump1, rate1))


def _layers_graph(n_segments: int) -> ca.Function:
    """``(s (N+1), b (N+1), p (6)) -> (θ (N+1), end (2))``: the angles
    ``atan((s − s₀)/a) + δθ₀·exp(−s/ℓ₀) + δθ₁·exp((s − 1)/ℓ₁)`` at the nodes ``s`` (``p`` =
    (s₀, 1/a, δθ₀, −1/ℓ₀, δθ₁, 1/ℓ₁)) and the end ``Σ b (cos θ, sin θ)`` of the curve, in
    one call (as numpy operations, two dozen calls)."""
    s, b, p = ca.MX.sym("s", n_segments + 1), ca.MX.sym("b", n_segments + 1), ca.MX.sym("p", 6)
    theta = ca.atan((s - p[0]) * p[1]) + p[2] * ca.exp(s * p[3])
    theta = theta + p[4] * ca.exp((s - 1.0) * p[5])
    end = ca.vertcat(ca.dot(b, ca.cos(theta)), ca.dot(b, ca.sin(theta)))
    return ca.Function("catenary_layers", [s, b, p], [theta, end])


@lru_cache(maxsize=16)
def _layers_function(n_segments: int) -> CompiledFunction:
    """The compiled (when possible) :func:`_layers_graph`."""
    return CompiledFunction("catenary_layers", (n_segments,), partial(_layers_graph, n_segments))


def catenary_start(
    th0: float, th1: float, chord: Array, pi_g: float, mesh: Mesh
) -> tuple[Array, Array] | None:
    """Node angles ``(N+1,)`` [rad] and multipliers ``(2,)`` of the layered catenary of unit
    length from the origin to ``chord`` ``(2,)`` (horizontal, z; units of L) between the
    clamp angles ``th0`` and ``th1``; the angles are continuous and start at ``th0`` modulo
    2π (the caller fixes the ends). None where the catenary does not apply: a span below
    :data:`MIN_SPAN` or a boundary layer turning by more than :data:`MAX_LAYER_TURN`. A
    refitted chord that would leave the unit disc (or fall below the span) is not used."""
    span, rise = float(chord[0]), float(chord[1])
    if not (span >= MIN_SPAN and span * span + rise * rise < 1.0):
        return None
    layers = _layers_function(mesh.n_segments)
    fit_span, fit_rise = span, rise
    for _ in range(FIT_ROUNDS):
        first = _layers(th0, th1, fit_span, fit_rise, pi_g)
        if first is None:
            return None
        end_x, end_z = layers(mesh.s, mesh.b, first[2])[1].tolist()
        fit_span, fit_rise = fit_span + span - end_x, fit_rise + rise - end_z
        if not (fit_span >= MIN_SPAN and fit_span * fit_span + fit_rise * fit_rise < 1.0):
            fit_span, fit_rise = span, rise
            break
    found = _layers(th0, th1, fit_span, fit_rise, pi_g)
    if found is None:
        return None
    a, low, par = found
    theta = layers(mesh.s, mesh.b, par)[0]
    return theta, np.array([-pi_g * a, pi_g * (low - 1.0)])


def heavy_start(can: Canonical, mesh: Mesh, angles: PlanarAngles) -> tuple[Array, Array] | None:
    """The planar Newton's cold start of the canonical segment ``can`` with end angles
    ``angles`` when it is heavy (``Π >= HEAVY_GRAVITY_NUMBER``): :func:`catenary_start`
    meeting the end angles exactly (the end one on its winding nearest to the chain's), and
    its multipliers; None for a light segment and where the catenary does not apply."""
    if can.pi_g < HEAVY_GRAVITY_NUMBER:
        return None
    assert can.chord is not None
    (th0, _), (th1, _) = angles
    found = catenary_start(th0, th1, np.array([can.chord[0], can.chord[2]]), can.pi_g, mesh)
    if found is None:
        return None
    theta, lam = found
    theta += th0 - theta[0]
    theta[0] = th0
    theta[-1] += math.remainder(th1 - theta[-1], 2.0 * math.pi)
    return theta, lam
