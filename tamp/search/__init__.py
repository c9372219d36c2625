"""The TAMP search (``--planner tamp``): a hybrid best-first search over action sets whose
edges come from a macro table and samplers and are judged by the geometric oracle.

- :mod:`~tamp.search.macros`: the macro table (what one manipulator may do in a set)
- :mod:`~tamp.search.samplers`: continuous choices (line, lift, partner, control law)
- :mod:`~tamp.search.successors`, :mod:`~tamp.search.repairs`: candidate action sets
- :mod:`~tamp.search.oracle`: judging a set as the validator replays it
- :mod:`~tamp.search.estimate`: the admissible estimate of the sets left
- :mod:`~tamp.search.best_first`, :mod:`~tamp.search.exhaustive`: the searches
- :mod:`~tamp.search.run`: ``plan_tamp``
"""

from tamp.search.options import SearchOptions
from tamp.search.run import plan_tamp

__all__ = ["SearchOptions", "plan_tamp"]
