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
:mod:`geometry.guess` (the multipliers do most of it), and the guess is one small compiled call
(:func:`catenary_start`: the root solves, the refit and the angles) where the Bézier
curve's compiled length search is the largest function a cold planar solve calls.
:func:`scalar_catenary_start` is the same start in Python scalars and numpy: its
definition, the tests' reference and the fallback.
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


def _chord_fits(span: float, rise: float) -> bool:
    """Whether a chord ``(span, rise)`` (units of L) takes the catenary: a span of at least
    :data:`MIN_SPAN` inside the unit disc (``_refit_function_sx`` states it as a graph)."""
    return span >= MIN_SPAN and span * span + rise * rise < 1.0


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


def layer_angles(s: Array, b: Array, par: Array) -> tuple[Array, Array]:
    """The angles ``atan((s − s₀)/a) + δθ₀·exp(−s/ℓ₀) + δθ₁·exp((s − 1)/ℓ₁)`` ``(N+1,)`` at
    the nodes ``s`` (``par`` = (s₀, 1/a, δθ₀, −1/ℓ₀, δθ₁, 1/ℓ₁), :func:`_layers`) and the end
    ``Σ b (cos θ, sin θ)`` ``(2,)`` of the curve (numpy: the formula the compiled start
    evaluates, and its fallback)."""
    theta = np.arctan((s - par[0]) * par[1]) + par[2] * np.exp(s * par[3])
    theta = theta + par[4] * np.exp((s - 1.0) * par[5])
    return theta, np.array([b @ np.cos(theta), b @ np.sin(theta)])


ROOT_STEPS = 16
"""Newton steps of :func:`catenary_parameter` in the compiled start (each a no-op once the
iteration has converged, as the scalar loop stops there; 4–7 are taken on the bench's heavy
cases): a root not converged within them makes the start fall back to the scalar path."""


def _root_graph(span: ca.SX, rise: ca.SX) -> tuple[ca.SX, ca.SX]:
    """:func:`catenary_parameter` as a graph: ``a`` and whether it converged (1 or 0), the
    same operations step by step."""
    r = ca.sqrt(1.0 - rise * rise) / span
    u = ca.if_else(r < 3.0, ca.sqrt(6.0 * (r - 1.0)), ca.log(2.0 * r * ca.log(2.0 * r)))
    u = ca.fmax(u, 1e-8)
    done = ca.SX(0.0)
    for _ in range(ROOT_STEPS):
        f = ca.sinh(u) / u - r
        slope = (u * ca.cosh(u) - ca.sinh(u)) / (u * u)
        nxt = ca.if_else(slope > 0.0, u - f / slope, 0.5 * u)
        nxt = ca.if_else(nxt > 0.0, nxt, 0.5 * u)
        converged = ca.fabs(nxt - u) <= 1e-14 * u
        u = ca.if_else(done, u, nxt)
        done = ca.fmax(done, converged)
    return span / (2.0 * u), done


def _layers_function_sx() -> ca.Function:
    """:func:`_layers` as an SX function ``(q (5), fit (2)) -> (par (6), applies,
    converged, a, s₀)`` for ``q`` = (θ₀, θ₁, span, rise, Π) and the fitted chord ``fit``:
    the parameters of :func:`layer_angles`, whether both layers turn by at most
    :data:`MAX_LAYER_TURN` and whether the root converged (1 or 0)."""
    q, fit = ca.SX.sym("q", 5), ca.SX.sym("fit", 2)
    th0, th1, pi_g = q[0], q[1], q[4]
    a, converged = _root_graph(fit[0], fit[1])
    low = a * ca.sinh((0.5 * fit[0] - a * ca.atanh(fit[1])) / a)
    jump0 = ca.remainder(th0 - ca.atan(-low / a), 2.0 * math.pi)
    jump1 = ca.remainder(th1 - ca.atan((1.0 - low) / a), 2.0 * math.pi)
    applies = ca.fmax(ca.fabs(jump0), ca.fabs(jump1)) <= MAX_LAYER_TURN
    rate0 = ca.sqrt(pi_g * ca.hypot(a, low))
    rate1 = ca.sqrt(pi_g * ca.hypot(a, 1.0 - low))
    par = ca.vertcat(low, 1.0 / a, jump0, -rate0, jump1, rate1)
    return ca.Function("catenary_layers", [q, fit], [par, applies, converged, a, low])


def _refit_function_sx() -> ca.Function:
    """``(q (5), fit (2), end (2), stopped) -> (fit', stopped')``: one refit round of
    :func:`scalar_catenary_start` (the chord corrected by the miss ``end − chord``; the
    chord itself, and stop, where that leaves the unit disc or falls below the span)."""
    q, fit, end = ca.SX.sym("q", 5), ca.SX.sym("fit", 2), ca.SX.sym("end", 2)
    stopped = ca.SX.sym("stopped")
    span, rise = q[2], q[3]
    new_span, new_rise = fit[0] + span - end[0], fit[1] + rise - end[1]
    valid = ca.logic_and(new_span >= MIN_SPAN, new_span * new_span + new_rise * new_rise < 1.0)
    out = ca.if_else(stopped, fit, ca.if_else(valid, ca.vertcat(new_span, new_rise), q[2:4]))
    stop = ca.logic_or(stopped, ca.logic_not(valid))
    return ca.Function("catenary_refit", [q, fit, end, stopped], [out, stop])


def _start_graph(n_segments: int) -> ca.Function:
    """``(s (N+1), b (N+1), q (5)) -> (θ (N+1), λ (2), flags (2))``: the layered catenary of
    :func:`scalar_catenary_start` for ``q`` = (θ₀, θ₁, span, rise, Π) in one call (the
    root solves, the refits and the evaluations of the angles, the same operations), and
    the flags (it applies: every fit's layers turn by at most :data:`MAX_LAYER_TURN`; every
    root converged). ``θ`` and ``λ`` are meaningless where it does not apply."""
    s, b, q = ca.MX.sym("s", n_segments + 1), ca.MX.sym("b", n_segments + 1), ca.MX.sym("q", 5)
    layers, refit = _layers_function_sx(), _refit_function_sx()
    fit: ca.MX = q[2:4]
    stopped: ca.MX | float = 0.0
    applies: ca.MX | float = 1.0
    converged: ca.MX | float = 1.0
    for _ in range(FIT_ROUNDS):
        par, ok, conv, _, _ = layers(q, fit)
        # a round after a stop is not taken: its flags do not count
        applies = applies * ca.if_else(stopped, 1.0, ok)
        converged = converged * ca.if_else(stopped, 1.0, conv)
        theta = _angles_mx(s, par)
        end = ca.vertcat(ca.dot(b, ca.cos(theta)), ca.dot(b, ca.sin(theta)))
        fit, stopped = refit(q, fit, end, stopped)
    par, ok, conv, a, low = layers(q, fit)
    pi_g = q[4]
    lam = ca.vertcat(-pi_g * a, pi_g * (low - 1.0))
    flags = ca.vertcat(applies * ok, converged * conv)
    return ca.Function("catenary_start", [s, b, q], [_angles_mx(s, par), lam, flags])


def _angles_mx(s: ca.MX, par: ca.MX) -> ca.MX:
    """:func:`layer_angles`' angles, for MX node arrays."""
    theta = ca.atan((s - par[0]) * par[1]) + par[2] * ca.exp(s * par[3])
    return theta + par[4] * ca.exp((s - 1.0) * par[5])


@lru_cache(maxsize=16)
def _start_function(n_segments: int) -> CompiledFunction:
    """The compiled (when possible) :func:`_start_graph`."""
    return CompiledFunction("catenary_start", (n_segments,), partial(_start_graph, n_segments))


def catenary_start(
    th0: float, th1: float, chord: Array, pi_g: float, mesh: Mesh
) -> tuple[Array, Array] | None:
    """Node angles ``(N+1,)`` [rad] and multipliers ``(2,)`` of the layered catenary of unit
    length from the origin to ``chord`` ``(2,)`` (horizontal, z; units of L) between the
    clamp angles ``th0`` and ``th1``; the angles are continuous and start at ``th0`` modulo
    2π (the caller fixes the ends). None where the catenary does not apply: a span below
    :data:`MIN_SPAN` or a boundary layer turning by more than :data:`MAX_LAYER_TURN`. A
    refitted chord that would leave the unit disc (or fall below the span) is not used.
    One compiled call (:func:`_start_graph`); the scalar path
    (:func:`scalar_catenary_start`) where its root has not converged."""
    span, rise = float(chord[0]), float(chord[1])
    if not _chord_fits(span, rise):
        return None
    theta, lam, flags = _start_function(mesh.n_segments)(
        mesh.s, mesh.b, np.array((th0, th1, span, rise, pi_g))
    )
    applies, converged = flags.tolist()
    if not converged:
        return scalar_catenary_start(th0, th1, chord, pi_g, mesh)
    return (theta, lam) if applies else None


def scalar_catenary_start(
    th0: float, th1: float, chord: Array, pi_g: float, mesh: Mesh
) -> tuple[Array, Array] | None:
    """:func:`catenary_start` in Python scalars and numpy (its definition, and its fallback)."""
    span, rise = float(chord[0]), float(chord[1])
    if not _chord_fits(span, rise):
        return None
    fit_span, fit_rise = span, rise
    for _ in range(FIT_ROUNDS):
        first = _layers(th0, th1, fit_span, fit_rise, pi_g)
        if first is None:
            return None
        end_x, end_z = layer_angles(mesh.s, mesh.b, first[2])[1].tolist()
        fit_span, fit_rise = fit_span + span - end_x, fit_rise + rise - end_z
        if not _chord_fits(fit_span, fit_rise):
            fit_span, fit_rise = span, rise
            break
    found = _layers(th0, th1, fit_span, fit_rise, pi_g)
    if found is None:
        return None
    a, low, par = found
    return layer_angles(mesh.s, mesh.b, par)[0], np.array([-pi_g * a, pi_g * (low - 1.0)])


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
