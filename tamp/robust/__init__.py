"""Robustness to what is not known exactly (docs/robustness.md): robust validation of a plan
on an ensemble of perturbed problems (:func:`robust_validate`) and robust planning
(:func:`tamp.robust.plan.plan_robust`)."""

from tamp.robust.validate import Failure, RobustReport, WorstSlack, robust_validate

__all__ = ["Failure", "RobustReport", "WorstSlack", "robust_validate"]
