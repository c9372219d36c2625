"""The heuristic planner of Shah & Shah (ICRA 2016) §V, one module per algorithm:

- :mod:`~tamp.heuristic.align_list`: Algorithm 1 ``AlignReferencePointList``
- :mod:`~tamp.heuristic.resolve`: Algorithm 2 ``ResolveInterlinkConflict``
- :mod:`~tamp.heuristic.reposition`: Algorithm 3 ``AttemptRepositionResolution``
- :mod:`~tamp.heuristic.ref_points`: Algorithm 4 ``DetermineRefPointsToAlign`` (eq. 14)
- :mod:`~tamp.heuristic.geometric`: Algorithm 5 ``ComputeGeometricResolution`` (eqs. 15–22)

with the ``AlignReferencePoint`` macro (:mod:`~tamp.heuristic.align`), the corresponding
cables of Fig. 3 (:mod:`~tamp.heuristic.corresponding`) and the planner memory
(:mod:`~tamp.heuristic.memory`).
"""

from tamp.heuristic.run import plan_heuristic

__all__ = ["plan_heuristic"]
