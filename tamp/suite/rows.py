"""The row of a benchmark run: one problem × planner × seed, as plain facts.

The row vocabulary is declared once here: :class:`RowStatus` (the planner's
:class:`~tamp.planner.PlanStatus` values plus ``invalid-plan``) and the fields of
:class:`Row`, from which the JSON form (:meth:`Row.to_data`, :func:`row_from_data`), the
text table and the results files are derived.
"""

from __future__ import annotations

import enum
from collections.abc import Sequence
from dataclasses import dataclass, field, fields
from typing import Any

from domain.plan import Plan
from tamp.planning import Answer, PlanStatus

BENCH_FORMAT = "dlotamp-bench/1"
"""The ``format`` of a results document (``dlotamp bench -o RESULTS.json``)."""


class RowStatus(enum.Enum):
    """How one task of a run ended; code branches on this, never on ``Row.reason``.

    The :class:`~tamp.planner.PlanStatus` values, plus ``INVALID_PLAN``: the planner
    returned a plan that the validator rejects, and ``OUT_OF_MEMORY``: an allocation failed
    (``MemoryError``, e.g. beyond ``--memory-limit``). ``TIMEOUT`` is also the status of a
    task killed at its hard wall limit, ``ERROR`` that of a task whose worker crashed (the
    kernel's OOM killer included), and ``INFEASIBLE`` that of a problem whose initial state
    breaks a rule.
    """

    SOLVED = PlanStatus.SOLVED.value
    NO_PLAN = PlanStatus.NO_PLAN.value
    TIMEOUT = PlanStatus.TIMEOUT.value
    INVALID_PLAN = "invalid-plan"
    OUT_OF_MEMORY = "out-of-memory"
    ERROR = PlanStatus.ERROR.value
    INFEASIBLE = PlanStatus.INFEASIBLE.value

    @classmethod
    def of(cls, status: PlanStatus) -> RowStatus:
        """The row status of a planner's ``status`` (the same value)."""
        return cls(status.value)


@dataclass(frozen=True, slots=True)
class Row:
    """One benchmark result (pickles; a worker returns it).

    ``file`` is the problem file as the suite named it, ``problem`` its name; ``planner``
    and ``seed`` say what ran. ``status`` is a :class:`RowStatus`; ``success`` is True when
    a plan was returned and ``valid`` is the validator's verdict on it (False without a
    plan); ``motion_valid`` is its verdict with :data:`domain.validate.MOTION_SAMPLES`
    states checked inside every set's motion as well (docs/format.md; the paper checks only
    set ends).
    ``time_s`` is the planner's wall time [s] (for a task killed at its hard limit, the time
    until it was killed). ``action_sets`` / ``actions`` count the plan (0 without
    one); ``shape_solves`` and ``oracle_calls`` are the planner's counters (0 when it does
    not report them). ``peak_rss_mb`` is the worker's resident-memory high-water mark after
    the task and ``rss_growth_mb`` how much the task raised it (``ru_maxrss``, MB; a
    persistent worker that peaked higher before shows a growth of 0). ``cables``,
    ``interlinks`` and ``manipulators`` give the problem's size; ``family`` and ``expected``
    (``feasible`` / ``infeasible`` / '') come from the problem's metadata. ``reason`` says
    why a run did not solve ('' on success). ``counters`` holds every integer counter of
    the planner's stats (nested ones as ``outer.inner``: ``shape_memo_hits``,
    ``resolutions.single_step``, ``expansions``...; a planner that proves bounds adds
    ``lower_bound`` and ``gap``). ``robust_share`` and ``worst_slack``
    (``bench --robust``) are the share of ensemble members on which the plan is valid and
    the smallest interlink slack [m] over every set and member
    (:func:`tamp.robust.robust_validate`); None without ``--robust`` or without a valid plan
    (``worst_slack`` also without interlinks). ``answer`` is the kind of answer
    (:class:`tamp.planner.Answer` by value: ``unsolvable-proven``, ``solved-optimally``…);
    None for a task that ended without a planner's result (killed, crashed) or in a file
    from before it existed. ``sim_valid`` (``bench --simulate``) is whether the plan, valid
    at set ends, is also valid executed in MuJoCo (docs/simulation.md); None without
    ``--simulate`` or without such a plan. ``plan`` is the returned plan, carried
    back from the worker (``bench --plans DIR`` keeps it) and not part of the row's data
    (:data:`ROW_FIELDS`, :meth:`to_data`) or its equality.
    """

    file: str
    problem: str
    planner: str
    seed: int
    status: RowStatus
    success: bool
    valid: bool
    motion_valid: bool
    time_s: float
    action_sets: int = 0
    actions: int = 0
    shape_solves: int = 0
    oracle_calls: int = 0
    peak_rss_mb: float = 0.0
    rss_growth_mb: float = 0.0
    cables: int = 0
    interlinks: int = 0
    manipulators: int = 0
    family: str = ""
    expected: str = ""
    reason: str = ""
    counters: dict[str, int] = field(default_factory=dict)
    robust_share: float | None = None
    worst_slack: float | None = None
    answer: str | None = None
    sim_valid: bool | None = None
    plan: Plan | None = field(default=None, compare=False, repr=False, metadata={"data": False})

    def __post_init__(self) -> None:
        if not isinstance(self.status, RowStatus):
            raise TypeError(f"status must be a RowStatus, got {self.status!r}")

    @property
    def invalid_plan(self) -> bool:
        """True when the planner returned a plan that the validator rejects."""
        return self.status is RowStatus.INVALID_PLAN

    @property
    def key(self) -> tuple[str, str, int]:
        """What a resumed run matches on: (problem file, planner, seed)."""
        return (self.file, self.planner, self.seed)

    def facts(self) -> tuple[Any, ...]:
        """The row without what varies between runs: what two executors must agree on.

        Times, memory and the reason's text vary; so do shape solves and oracle calls,
        which depend on what a worker's caches already hold and, on a timeout, on how far
        the search got."""
        return (
            self.file,
            self.problem,
            self.planner,
            self.seed,
            self.status,
            self.valid,
            self.motion_valid,
            self.action_sets,
            self.actions,
        )

    def to_data(self) -> dict[str, Any]:
        """The row as plain JSON data (status by value)."""
        data = {f: getattr(self, f) for f in ROW_FIELDS}
        data["status"] = self.status.value
        data["counters"] = dict(self.counters)
        return data


ROW_FIELDS: tuple[str, ...] = tuple(f.name for f in fields(Row) if f.metadata.get("data", True))
"""The data fields of :class:`Row`, in order (the keys of its JSON form)."""
OPTIONAL_FIELDS = frozenset({"robust_share", "worst_slack", "answer", "sim_valid"})
"""Row fields a results file may omit (None then)."""


MAX_MEASURE = 1e9
"""The largest time [s] or memory [MB] a row may hold (31 years, a petabyte)."""
MAX_COUNT = 10**12
"""The largest count (sets, actions, solves, size...) a row may hold."""
MAX_SEED = 2**63


def row_from_data(data: Any, where: str) -> Row:
    """The :class:`Row` of JSON data written by :meth:`Row.to_data`.

    Raises ValueError naming ``where`` (e.g. ``results.jsonl: line 3``) and the field for a
    missing or unknown field, a wrong type, an unknown status, a time or memory that is NaN,
    infinite, negative or above :data:`MAX_MEASURE`, a count that is negative or above
    :data:`MAX_COUNT`, and a seed or counter beyond ``±2**63``.
    """
    if not isinstance(data, dict):
        raise ValueError(f"{where}: a row must be an object, got {type(data).__name__}")
    unknown = sorted(set(data) - set(ROW_FIELDS))
    if unknown:
        raise ValueError(f"{where}: unknown row field {unknown[0]!r}")
    values: dict[str, Any] = {}
    for f in fields(Row):
        if f.name not in ROW_FIELDS:
            continue
        if f.name not in data and f.name in OPTIONAL_FIELDS:
            continue  # a row of a run without --robust, or from before it existed
        if f.name not in data:
            raise ValueError(f"{where}: missing row field {f.name!r}")
        value = data[f.name]
        if f.name == "answer":
            answers = [a.value for a in Answer]
            if value is not None and value not in answers:
                raise ValueError(f"{where}: answer: {value!r} is not one of {answers} or null")
            values[f.name] = value
            continue
        if f.name == "sim_valid":
            if value is not None and not isinstance(value, bool):
                raise ValueError(f"{where}: sim_valid: expected true, false or null, got {value!r}")
            values[f.name] = value
            continue
        if f.name in OPTIONAL_FIELDS:
            if value is not None and not _has_type(value, "float"):
                raise ValueError(f"{where}: {f.name}: expected a number or null, got {value!r}")
            values[f.name] = None if value is None else float(value)
            continue
        if f.name == "counters":
            if not isinstance(value, dict) or not all(
                isinstance(k, str) and _has_type(v, "int") and abs(v) < MAX_SEED
                for k, v in value.items()
            ):
                raise ValueError(f"{where}: counters: expected names to integers, got {value!r}")
        elif f.name == "status":
            try:
                value = RowStatus(value)
            except ValueError:
                known = ", ".join(s.value for s in RowStatus)
                raise ValueError(f"{where}: status: {value!r} is not one of {known}") from None
        elif not _has_type(value, f.type):
            raise ValueError(f"{where}: {f.name}: expected {f.type}, got {value!r}")
        elif f.type == "float" and not 0.0 <= value <= MAX_MEASURE:  # NaN fails both
            raise ValueError(f"{where}: {f.name}: expected 0 to {MAX_MEASURE:g}, got {value!r}")
        elif f.name == "seed" and not abs(value) < MAX_SEED:
            raise ValueError(f"{where}: seed: expected |seed| < 2**63, got {value!r}")
        elif f.type == "int" and f.name != "seed" and not 0 <= value <= MAX_COUNT:
            raise ValueError(f"{where}: {f.name}: expected 0 to {MAX_COUNT}, got {value!r}")
        values[f.name] = float(value) if f.type == "float" else value
    return Row(**values)


def _has_type(value: Any, kind: object) -> bool:
    if kind == "bool":
        return isinstance(value, bool)
    if kind == "int":
        return isinstance(value, int) and not isinstance(value, bool)
    if kind == "float":
        return isinstance(value, int | float) and not isinstance(value, bool)
    return isinstance(value, str)


def results_data(rows: Sequence[Row]) -> dict[str, Any]:
    """The results document of a run: ``{"format": "dlotamp-bench/1", "rows": [...]}``."""
    return {"format": BENCH_FORMAT, "rows": [r.to_data() for r in rows]}


def format_table(rows: Sequence[Row]) -> str:
    """The rows as a fixed-width text table, one line per row under a header.

    ``valid`` reads ``-`` when there is no plan to validate; ``motion`` is the verdict with
    motion samples (``Row.motion_valid``), ``-`` when the plan is not valid at set ends;
    ``sim`` (``bench --simulate``) the verdict in MuJoCo (``Row.sim_valid``), ``-`` when
    the plan was not simulated.
    """
    wp = max([len("problem"), *(len(r.problem) for r in rows)]) + 2
    wn = max([len("planner"), *(len(r.planner) for r in rows)]) + 2
    lines = [
        f"{'problem':<{wp}}{'planner':<{wn}}{'status':<14}{'valid':>5}{'motion':>7}{'time s':>8}"
        f"{'sets':>6}{'actions':>8}{'solves':>8}{'oracle':>8}  reason"
    ]
    robust = any(r.robust_share is not None for r in rows)
    if robust:
        lines[0] = lines[0].replace("  reason", f"{'robust':>8}{'slack m':>9}  reason")
    simulated = any(r.sim_valid is not None for r in rows)
    if simulated:
        lines[0] = lines[0].replace("  reason", f"{'sim':>5}  reason")
    for r in rows:
        valid = "-" if not r.success else "yes" if r.valid else "NO"
        motion = "-" if not r.valid else "yes" if r.motion_valid else "NO"
        lines.append(
            f"{r.problem:<{wp}}{r.planner:<{wn}}{r.status.value:<14}{valid:>5}{motion:>7}"
            f"{r.time_s:>8.2f}"
            f"{r.action_sets:>6}{r.actions:>8}{r.shape_solves:>8}{r.oracle_calls:>8}"
            + (_robust_cells(r) if robust else "")
            + (f"{_yes_no(r.sim_valid):>5}" if simulated else "")
            + f"  {r.reason}"
        )
    return "\n".join(lines)


def _robust_cells(r: Row) -> str:
    """``bench --robust`` columns: the robust share [%] and the worst slack [m], or -."""
    share = "-" if r.robust_share is None else f"{100 * r.robust_share:.0f}%"
    slack = "-" if r.worst_slack is None else f"{r.worst_slack:.3f}"
    return f"{share:>8}{slack:>9}"


def _yes_no(value: bool | None) -> str:
    return "-" if value is None else "yes" if value else "NO"
