"""Cable geometry: poses, the heavy Kirchhoff rod shape solver, the similarity cache.

Pure numerics; imports nothing else of the project (docs/shape-model.md, docs/format.md).
"""

from geometry.pose import Pose, RodParams
from geometry.shape import Shape, ShapeReason
from geometry.similarity import ShapeCache
from geometry.solve import SolverOptions, solve_hanging, solve_segment

__all__ = [
    "Pose",
    "RodParams",
    "Shape",
    "ShapeCache",
    "ShapeReason",
    "SolverOptions",
    "solve_hanging",
    "solve_segment",
]
