"""The symbolic (task) half of the TAMP design: the operators and streams of the domain,
declared once as data, and everything derived from them.

- :mod:`domain.symbolic.streams`: what the geometric oracle may certify (:data:`STREAMS`,
  :class:`Certificate`);
- :mod:`domain.symbolic.operators`: the operator table (:data:`OPERATORS`) and the
  :class:`Step` of a symbolic plan;
- :mod:`domain.symbolic.topology` and :mod:`domain.symbolic.candidates`: the static facts
  and the candidate certificates of a problem (pure functions of its data);
- :mod:`domain.symbolic.model`: the unified-planning model (:func:`build_up_problem`);
- :mod:`domain.symbolic.facts`: ground facts (the model's initial state, the facts a
  geometric state determines, by which the TAMP search asks the table what it may do) and
  operators grounded on them;
- :mod:`domain.symbolic.pddl` and :mod:`domain.symbolic.plan_text`: the PDDL files of the
  model and the PDDL text of its plans;
- :mod:`domain.symbolic.realise`: the steps any planner's plan realises.

The domain names the facts; which hold is the planner's oracle's to say
(:mod:`tamp.symbolic.oracle`), and the domain never imports it.
"""

from domain.symbolic.candidates import candidate_certificates
from domain.symbolic.model import build_up_problem, steps_of, symbolic_environment
from domain.symbolic.operators import OPERATORS, PREDICATES, Operator, Step
from domain.symbolic.streams import GEOMETRIC, STREAMS, Certificate, Stream

__all__ = [
    "GEOMETRIC",
    "OPERATORS",
    "PREDICATES",
    "STREAMS",
    "Certificate",
    "Operator",
    "Step",
    "Stream",
    "build_up_problem",
    "candidate_certificates",
    "steps_of",
    "symbolic_environment",
]
