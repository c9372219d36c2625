"""The planar segment's fused Newton step as loops (issue 21, item 5: speed on heavy cables).

The same step as :func:`geometry.banded_step.kkt_outputs` on the planar energy (the
outputs of :func:`step_graph` are those of ``kkt_outputs``, so
:func:`geometry.banded_step.banded_step_kkt` drives it unchanged), built as a CasADi
``MX`` graph of vector operations and two scans over the free nodes instead of an
unrolled ``SX`` expression: its generated code is a few kB whatever the mesh (unrolled,
330 kB of machine code at N = 80, which a cold solve fetched from memory at its first
step — after any other work, e.g. ``solve_bvp`` in ``bench/shape.py``, about 80 µs of a
0.5 ms solve).

The Hessian of the planar Lagrangian is tridiagonal (diagonal ``d_i``, off-diagonal
``−1/h_i``). The forward scan is the LDLᵀ factorisation of ``H + δI`` without pivoting,
``p_i = d_i + δ − l_{i−1}·o_{i−1}`` with ``l_{i−1} = o_{i−1}/p_{i−1}``, and the forward
substitution of the three right-hand sides ``[g, J₀ᵀ, J₁ᵀ]``,
``z_i = r_i − l_{i−1} z_{i−1}``; the backward scan is ``y_i = z_i/p_i − l_i y_{i+1}``
(the order of operations of :func:`geometry.banded_step._ldl` and ``_solve``).
"""

from __future__ import annotations

from functools import lru_cache

import casadi as ca

from geometry.banded_step import scalar_count

BLOCK = 8
"""Nodes per call of a scan's step function (a call costs about as much as a few nodes'
arithmetic): the free nodes are padded to a multiple of it with nodes that change
nothing (mask 0: unit pivot, no coupling, zero right-hand sides and energy)."""

# the forward scan's state: the previous node's pivot and coupling and z (3); λ (2), δ, Π
# (carried); the running sums of the bending and gravity energy, of c (2), of g and of
# the diagonal, max |diag|, the count of negative pivots and min |pivot|
_P, _O, _ZG, _LAM, _SHIFT, _PI, _BEND, _GRAV, _C, _GSUM, _DSUM, _DMAX, _NEG, _PMIN = (
    0, 1, 2, 5, 7, 8, 9, 10, 11, 13, 14, 15, 16, 17,
)  # fmt: skip
_STATE = 18
# a node's row: θ_{i−1}, θ_i, θ_{i+1}, 1/h_{i−1}, 1/h_i, coupling o_i, b_i, gravity_i, mask
_ROWS = 9
# a node's output: pivot, factor l_{i−1}, z (3), J₀, J₁, g
_OUTS = 8


@lru_cache(maxsize=1)
def _forward() -> ca.Function:
    """``(state, rows (9, BLOCK)) -> (state', out (8, BLOCK))``: for each node the energy
    terms and derivatives of :func:`geometry.planar._segment_graph` (same expressions),
    the LDLᵀ pivot of ``H + δI`` and the forward substitution of ``[g, J₀ᵀ, J₁ᵀ]``."""
    state, rows = ca.SX.sym("state", _STATE), ca.SX.sym("rows", _ROWS, BLOCK)
    cur = [state[i] for i in range(_STATE)]
    lam0, lam1, shift, pi_g = cur[_LAM], cur[_LAM + 1], cur[_SHIFT], cur[_PI]
    outs = []
    for j in range(BLOCK):
        th_p, th, th_n, ih_p, ih_n, off, b, grav, mask = (rows[k, j] for k in range(_ROWS))
        cos, sin = ca.cos(th), ca.sin(th)
        d_p, d_n = th - th_p, th_n - th
        dh_p, dh_n = d_p * ih_p, d_n * ih_n
        w = pi_g * grav
        g = w * cos + dh_p - dh_n
        diag = ih_p + ih_n - ((w + lam1 * b) * sin + lam0 * b * cos)
        diag = ca.if_else(mask > 0, diag, 1.0)
        j0, j1 = -b * sin, b * cos
        low = cur[_O] / cur[_P]
        piv = diag + shift - low * cur[_O]
        z = [r - low * cur[_ZG + k] for k, r in enumerate((g, j0, j1))]
        outs.append(ca.vertcat(piv, low, *z, j0, j1, g))
        nxt = list(cur)
        nxt[_P], nxt[_O] = piv, off
        nxt[_ZG : _ZG + 3] = z
        nxt[_BEND] = cur[_BEND] + d_p * dh_p
        nxt[_GRAV] = cur[_GRAV] + w * sin
        nxt[_C] = cur[_C] + b * cos
        nxt[_C + 1] = cur[_C + 1] + b * sin
        nxt[_GSUM] = cur[_GSUM] + g
        nxt[_DSUM] = cur[_DSUM] + ca.if_else(mask > 0, diag + off, 0.0)
        nxt[_DMAX] = ca.fmax(cur[_DMAX], ca.fabs(diag))
        nxt[_NEG] = cur[_NEG] + ca.if_else(piv < 0, 1, 0)
        nxt[_PMIN] = ca.if_else(mask > 0, ca.fmin(cur[_PMIN], ca.fabs(piv)), cur[_PMIN])
        cur = nxt
    return ca.Function("planar_fwd", [state, rows], [ca.vertcat(*cur), ca.horzcat(*outs)])


@lru_cache(maxsize=1)
def _backward() -> ca.Function:
    """``(state, rows (8, BLOCK)) -> (state', y (3, BLOCK))`` over the nodes in reverse
    order: a row is a node's forward output, ``state`` = (y (3) and factor ``l`` of the
    node after it, the running sum of all ``y``)."""
    state, rows = ca.SX.sym("state", 5), ca.SX.sym("rows", _OUTS, BLOCK)
    y: list[ca.SX] = [state[k] for k in range(3)]
    low_next, y_sum = state[3], state[4]
    outs = []
    for j in range(BLOCK):
        piv, low = rows[0, j], rows[1, j]
        y = [rows[2 + k, j] / piv - low_next * y[k] for k in range(3)]
        y_sum = y_sum + y[0] + y[1] + y[2]
        low_next = low
        outs.append(ca.vertcat(*y))
    return ca.Function(
        "planar_bwd", [state, rows], [ca.vertcat(*y, low_next, y_sum), ca.horzcat(*outs)]
    )


def step_graph(n_segments: int) -> ca.Function:
    """``(x (n), λ (2), par, δ, radius) ->`` the outputs of
    :func:`geometry.banded_step.kkt_outputs` for the planar segment of ``n_segments``
    (``n = N − 1`` free angles; ``par`` = (Δx, Δz, Π, θ₀, θ_N, 1/h, b, gravity) as in
    :func:`geometry.planar._segment_graph`)."""
    n = n_segments - 1
    pad = -n % BLOCK
    x, lam = ca.MX.sym("x", n), ca.MX.sym("lam", 2)
    par = ca.MX.sym("par", 5 + 3 * n_segments + 2)
    shift, radius = ca.MX.sym("shift"), ca.MX.sym("radius")
    th0, th1, pi_g = par[3], par[4], par[2]
    inv_h = par[5 : 5 + n_segments]
    b = par[5 + n_segments : 6 + 2 * n_segments]
    grav = par[6 + 2 * n_segments :]
    zeros = ca.DM.zeros(pad, 1)
    theta = ca.vertcat(th0, x, th1)
    columns: list[ca.MX | ca.DM] = [
        theta[:-2],
        x,
        theta[2:],
        inv_h[:-1],
        inv_h[1:],
        ca.vertcat(-inv_h[1:-1], 0),
        b[1:-1],
        grav[1:-1],
        ca.DM.ones(n, 1),
    ]
    # the padding: zeros, mask 0
    rows = ca.horzcat(*[ca.vertcat(col, zeros) for col in columns]).T
    blocks = (n + pad) // BLOCK
    state0: list[ca.MX | float] = [1.0, 0.0, 0.0, 0.0, 0.0, lam[0], lam[1], shift, pi_g, 0.0]
    state0 += [pi_g * grav[0] * ca.sin(th0), b[0] * ca.cos(th0), b[0] * ca.sin(th0)]
    state0 += [0.0, 0.0, 1.0, 0.0, ca.inf]
    states, fwd = _forward().mapaccum("planar_fwd_scan", blocks)(ca.vertcat(*state0), rows)
    last = states[:, -1]
    reverse = list(range(n + pad - 1, -1, -1))
    back_states, back = _backward().mapaccum("planar_bwd_scan", blocks)(
        ca.DM.zeros(5), fwd[:, reverse]
    )
    y = back[:, list(range(n + pad - 1, pad - 1, -1))].T  # (n, 3): y_g, y_0, y_1 by node
    y_g, y_j = y[:, 0], [y[:, 1], y[:, 2]]
    jac = [fwd[5, :n].T, fwd[6, :n].T]
    g = fwd[7, :n].T
    d_last = th1 - x[-1]
    bend = last[_BEND] + d_last * (d_last * inv_h[-1])
    f = 0.5 * bend + (last[_GRAV] + pi_g * grav[-1] * ca.sin(th1))
    c = [
        last[_C] + b[-1] * ca.cos(th1) - par[0],
        last[_C + 1] + b[-1] * ca.sin(th1) - par[1],
    ]
    schur = [[ca.dot(jac[a], y_j[k]) for k in range(2)] for a in range(2)]
    resid = [c[a] - ca.dot(jac[a], y_g) for a in range(2)]
    det = schur[0][0] * schur[1][1] - schur[0][1] * schur[1][0]
    adj = [[schur[1][1], -schur[0][1]], [-schur[1][0], schur[0][0]]]
    lam_new = [adj[a][0] / det * resid[0] + adj[a][1] / det * resid[1] for a in range(2)]
    dx = -(y_g + (y_j[0] * lam_new[0] + y_j[1] * lam_new[1]))
    size = ca.mmax(ca.fabs(dx))
    x_try = x + ca.if_else(size > radius, dx * (radius / size), dx)
    f_try, c_try = _merit(x_try, th0, th1, pi_g, inv_h, b, grav)
    c_try = [c_try[0] - par[0], c_try[1] - par[1]]
    scalars = [
        f,
        last[_GSUM],
        last[_DSUM],
        back_states[4, -1],
        last[_NEG],
        last[_PMIN],
        last[_DMAX],
        det,
        size,
        ca.dot(g, dx),
        *c,
        *lam_new,
        *(schur[a][k] for a in range(2) for k in range(2)),
        f_try,
        *c_try,
        ca.fabs(c[0]) + ca.fabs(c[1]),
        ca.fmax(ca.fabs(lam_new[0]), ca.fabs(lam_new[1])),
        ca.fabs(c_try[0]) + ca.fabs(c_try[1]),
    ]
    assert len(scalars) == scalar_count(2)
    outs = [ca.vertcat(*scalars), dx, ca.horzcat(*y_j), x_try]
    return ca.Function("planar_step", [x, lam, par, shift, radius], outs)


def _merit(
    y: ca.MX, th0: ca.MX, th1: ca.MX, pi_g: ca.MX, inv_h: ca.MX, b: ca.MX, grav: ca.MX
) -> tuple[ca.MX, list[ca.MX]]:
    """The energy and the chord sums ``Σ b (cos θ, sin θ)`` at the free angles ``y``."""
    theta = ca.vertcat(th0, y, th1)
    d = theta[1:] - theta[:-1]
    sin = ca.sin(theta)
    f = 0.5 * ca.dot(d, d * inv_h) + ca.dot(pi_g * grav, sin)
    return f, [ca.dot(b, ca.cos(theta)), ca.dot(b, sin)]
