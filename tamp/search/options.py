"""Options of the TAMP search (:func:`tamp.search.plan_tamp`), one frozen object."""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

from domain.validate import MOTION_SAMPLES

if TYPE_CHECKING:
    from domain.model import Uncertainty
    from tamp.planning import PlannerConfig


@dataclass(frozen=True, slots=True)
class SearchOptions:
    """How the hybrid search explores and discretises.

    ``weight``: w of the priority g + w·h while looking for the first plan (1 is A*; larger
    is greedier). ``guide``: the first search's penalty per interlink the preview
    (:mod:`tamp.search.preview`) predicts taut (0: order by the estimate alone).
    ``blend``: how far (0 to 1) the first search's estimate moves from the relaxed bound
    to the rounded one (:func:`tamp.search.estimate.blended`) on problems with at least
    ``blend_from`` manipulators; with fewer it orders by the relaxed bound alone.
    ``motion_samples`` is overridden by ``PlannerConfig.motion_samples`` when that is set
    (:func:`search_options`; ``plan --motion-samples``).
    ``optimize``: after the first plan keep searching (A*, w = 1) until the time limit for
    plans with fewer action sets, then fewer actions; None takes
    ``PlannerConfig.optimize``. ``motion_samples``: intermediate states checked
    along every set's motion (the validator's ``motion_samples``); 0 checks set ends only.
    ``line_fractions``: the "hold part-way" sampler's fractions of the straight line from a
    held grip to its clamp. ``lift_fractions``: fractions of the vertical interlink play a
    held grip is raised by. ``max_repositions``: repositions of one grasp before it must be
    clamped or released. ``pose_resolution``: position rounding [m] of the duplicate key.
    ``support_radius``: largest arc distance [m] from an interlink end to a grip the
    "support grasp" macro may take. ``max_expansions``: a hard cap on expanded nodes (0: none).
    ``enumerate_limit``: the most combinations of the manipulators' choices a node's
    candidate sets are enumerated from; above it they are built one manipulator at a time,
    keeping the ``beam_width`` best partial sets (:mod:`tamp.search.beam`).
    ``prove_no_plan``: check the cheap necessary conditions of :mod:`tamp.search.necessary`
    before the best-first search, and report NO_PLAN at once when one fails (the
    exhaustive search never uses them: it is their ground truth).
    ``portfolio``: run the paper's heuristic planner first, with at most
    ``portfolio_share`` of the time limit; its plan, when it is valid with
    ``motion_samples``, is the incumbent: the search then only looks for plans with fewer
    sets (or as many and fewer actions), and without ``optimize`` for at most ``patience``
    times what the incumbent took plus ``patience_floor_s`` seconds, then returns the
    better of the two. So tamp never does worse than the heuristic (tamp ⊇ heuristic).
    Not with ``robust``: the heuristic's plan is nominal.
    ``robust``: accept a set only if it also holds at the corners of this uncertainty
    (:mod:`tamp.robust.corners`); None (default) judges at the nominal parameters only.
    """

    weight: float = 2.0
    guide: float = 1.5
    blend: float = 0.5
    blend_from: int = 3
    optimize: bool | None = None
    motion_samples: int = MOTION_SAMPLES
    line_fractions: tuple[float, ...] = (0.5,)
    lift_fractions: tuple[float, ...] = (0.9,)
    max_repositions: int = 2
    pose_resolution: float = 0.01
    support_radius: float = 0.6
    max_expansions: int = 0
    enumerate_limit: int = 1024
    beam_width: int = 24
    prove_no_plan: bool = True
    portfolio: bool = True
    portfolio_share: float = 0.25
    patience: float = 2.0
    patience_floor_s: float = 1.0
    robust: Uncertainty | None = None

    def __post_init__(self) -> None:
        if not self.weight >= 1.0:
            raise ValueError(f"weight must be >= 1, got {self.weight}")
        if not self.guide >= 0:
            raise ValueError(f"guide must be >= 0, got {self.guide}")
        if not 0.0 <= self.blend <= 1.0:
            raise ValueError(f"blend must lie in [0, 1], got {self.blend}")
        if self.blend_from < 0:
            raise ValueError(f"blend_from must be >= 0, got {self.blend_from}")
        if self.motion_samples < 0:
            raise ValueError(f"motion_samples must be >= 0, got {self.motion_samples}")
        if any(not 0.0 < f < 1.0 for f in self.line_fractions):
            raise ValueError(f"line_fractions must lie in (0, 1), got {self.line_fractions}")
        if any(not 0.0 < f <= 1.0 for f in self.lift_fractions):
            raise ValueError(f"lift_fractions must lie in (0, 1], got {self.lift_fractions}")
        if self.max_repositions < 0:
            raise ValueError(f"max_repositions must be >= 0, got {self.max_repositions}")
        if not self.pose_resolution > 0:
            raise ValueError(f"pose_resolution must be > 0, got {self.pose_resolution}")
        if not self.support_radius >= 0:
            raise ValueError(f"support_radius must be >= 0, got {self.support_radius}")
        if self.enumerate_limit < 1:
            raise ValueError(f"enumerate_limit must be >= 1, got {self.enumerate_limit}")
        if self.beam_width < 1:
            raise ValueError(f"beam_width must be >= 1, got {self.beam_width}")
        if not 0.0 < self.portfolio_share <= 1.0:
            raise ValueError(f"portfolio_share must lie in (0, 1], got {self.portfolio_share}")
        if not (self.patience >= 0 and self.patience_floor_s >= 0):
            raise ValueError(
                f"patience and patience_floor_s must be >= 0, got {self.patience}, "
                f"{self.patience_floor_s}"
            )
        if self.max_expansions < 0:
            raise ValueError(f"max_expansions must be >= 0, got {self.max_expansions}")


def search_options(options: SearchOptions | None, config: PlannerConfig) -> SearchOptions:
    """``options`` (the defaults when None) with what ``config`` overrides: its
    ``motion_samples`` when set (``plan --motion-samples``)."""
    opts = options if options is not None else SearchOptions()
    if config.motion_samples is not None and config.motion_samples != opts.motion_samples:
        opts = replace(opts, motion_samples=config.motion_samples)
    return opts
