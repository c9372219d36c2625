"""Solver settings: one frozen configuration object (STYLE habit 1)."""

from __future__ import annotations

import math
from dataclasses import dataclass

from geometry.arguments import integer, real_number, require
from geometry.newton import NewtonOptions

MAX_SEGMENTS = 2000
"""Most mesh segments of a solve (the 3D rod's CasADi functions grow with them)."""
MAX_ITERATIONS = 10_000
"""Most Newton iterations of a solve."""


@dataclass(frozen=True, slots=True)
class SolverOptions:
    """Discretisation and solver settings.

    ``segments``: nodes − 1 of the 3D rod; ``planar_segments``: the same for the planar path
    (each an int in ``[2, MAX_SEGMENTS]``); ``grading``: mesh refinement towards clamps in
    [0, 1) (None: from Π); ``tolerance``: Newton step size [rad] at which a solve stops (the
    error after it is ~its square), in (0, 1); ``max_iter`` in ``[2, MAX_ITERATIONS]``;
    ``planar``: allow the planar fast path; ``ipopt_fallback``: try IPOPT when Newton fails
    on a 3D segment; ``retry_unstable``: when a solve lands on an unstable equilibrium,
    perturb and solve once more; ``cold_branches``: a cold 3D solve tries the twist
    branches ±2π too and keeps the lowest-energy stable equilibrium; ``out_of_plane``: a
    planar equilibrium stable in its plane is tested for stability out of it too, and left
    for a 3D one when it is not (:mod:`geometry.outofplane`; docs/shape-model.md), so
    ``stable`` means stable in 3D on both paths (the last five bools).
    A wrong type raises :class:`~geometry.arguments.ArgumentTypeError` (a ``TypeError``,
    also a ``ValueError``), a value out of range ``ValueError``; each names the field.
    """

    segments: int = 48
    planar_segments: int = 80
    grading: float | None = None
    tolerance: float = 1e-4
    max_iter: int = 60
    planar: bool = True
    ipopt_fallback: bool = True
    retry_unstable: bool = True
    cold_branches: bool = True
    out_of_plane: bool = True

    def __post_init__(self) -> None:
        for name in ("segments", "planar_segments"):
            integer(getattr(self, name), name, 2, MAX_SEGMENTS)
        integer(self.max_iter, "max_iter", 2, MAX_ITERATIONS)
        if not 0.0 < real_number(self.tolerance, "tolerance") < 1.0:
            raise ValueError(f"tolerance must be in (0, 1), got {self.tolerance}")
        if self.grading is not None and not 0.0 <= real_number(self.grading, "grading") < 1.0:
            raise ValueError(f"grading must be in [0, 1), got {self.grading}")
        for name in ("planar", "ipopt_fallback", "retry_unstable", "cold_branches", "out_of_plane"):
            require(getattr(self, name), bool, name, "True or False")

    def newton(self) -> NewtonOptions:
        return NewtonOptions(max_iter=self.max_iter, step_tol=self.tolerance)

    def grading_for(self, pi_g: float) -> float:
        """Mesh grading: none for light rods, up to 0.8 for boundary layers of width Π^-½."""
        if self.grading is not None:
            return self.grading
        return round(0.8 * min(1.0, max(0.0, math.log10(max(pi_g, 1e-12) / 10.0) / 3.0)), 1)
