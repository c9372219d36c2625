"""The symbolic planners: the operator table's model solved by an engine (Fast Downward,
pyperplan, any unified-planning engine) and refined against the geometry.

- :mod:`tamp.symbolic.oracle`: the geometric oracle, one function per stream;
- :mod:`tamp.symbolic.rules`: its reposition and list rules (paper Algorithms 5 and 4);
- :mod:`tamp.symbolic.certify`: eager certification and the PDDL export of ``dlotamp pddl``;
- :mod:`tamp.symbolic.action_sets`: a symbolic plan as action sets, by the operator table;
- :mod:`tamp.symbolic.refinement`: the counterexample-guided refinement loop;
- :mod:`tamp.symbolic.planner`: the planners of ``--planner fd|pyperplan|up:NAME``, each
  engine run by :mod:`tamp.symbolic.engine_child` in its own process group.
"""
