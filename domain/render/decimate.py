"""Fewer points for a drawn polyline: the Ramer–Douglas–Peucker simplification.

A cable is sampled every 2 cm for its pictures; a view of 40 cables over 53 states then holds
hundreds of thousands of points that no screen shows apart. :func:`simplify` keeps the
points a polyline needs to stay within a distance of the original, so that the animation
files stay small (docs/render.md).
"""

from __future__ import annotations

import numpy as np


def simplify(points: np.ndarray, tolerance: float) -> np.ndarray:
    """The points (m, 3) of the polyline ``points`` (n, 3) [m] that keep every dropped point
    within ``tolerance`` [m] of the simplified polyline (Ramer–Douglas–Peucker).

    The first and last points are always kept, and the kept points are in their order; a
    polyline of fewer than 3 points, or ``tolerance`` <= 0, is returned as it is. Raises
    ValueError for ``points`` that are not of shape (n, 3).
    """
    pts = np.asarray(points, float)
    if pts.ndim != 2 or pts.shape[1] != 3:
        raise ValueError(f"points must be of shape (n, 3), got {pts.shape}")
    if len(pts) < 3 or tolerance <= 0:
        return pts
    keep = np.zeros(len(pts), bool)
    keep[[0, -1]] = True
    stack = [(0, len(pts) - 1)]
    while stack:
        first, last = stack.pop()
        if last - first < 2:
            continue
        inner = pts[first + 1 : last]
        distance = _distance_to_segment(inner, pts[first], pts[last])
        worst = int(np.argmax(distance))
        if distance[worst] > tolerance:
            split = first + 1 + worst
            keep[split] = True
            stack += [(first, split), (split, last)]
    return pts[keep]


def _distance_to_segment(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distances (k,) [m] of the points ``p`` (k, 3) to the segment from ``a`` to ``b``."""
    ab = b - a
    length2 = float(ab @ ab)
    t = np.zeros(len(p)) if length2 == 0.0 else np.clip((p - a) @ ab / length2, 0.0, 1.0)
    return np.linalg.norm(p - (a + t[:, None] * ab), axis=1)
