"""Seeded scenario generators (``dlotamp generate FAMILY -n N --seed S -o DIR``).

Every family is a plain function ``(rng, name, options, seed) -> Draft`` named in
:data:`FAMILIES` by module path and function name and imported only when asked for, like
:data:`tamp.planner.PLANNERS`. :func:`generate_problem` runs it with a ``random.Random``
seeded from the family, the seed and an attempt number; a draw that does not make a valid
scenario (:class:`~tamp.generate.builder.Reject`) is drawn again with the next attempt, so
the output depends on (family, seed, options) only: same seed, same bytes.

Problem ``i`` of ``generate_problems(family, n, seed)`` is ``generate_problem(family,
seed + i)``: any one problem of a suite can be regenerated alone. :func:`iter_problems`
makes them one at a time, so that a caller can write each as it is made. Sizes are bounded
(:data:`MAX_PROBLEMS`, :data:`MAX_CABLES`; docs/generate.md "Limits").
"""

from __future__ import annotations

import importlib
import logging
import random
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from typing import Any

from tamp.generate.builder import GenerationError, ProblemData, Reject, load

__all__ = [
    "ACCEPTED",
    "FAMILIES",
    "Draft",
    "GenerationError",
    "Generated",
    "OPTION_FLAGS",
    "Options",
    "generate_problem",
    "generate_problems",
    "iter_problems",
    "problem_name",
]

log = logging.getLogger(__name__)

FAMILIES: dict[str, tuple[str, str]] = {
    "bay": ("tamp.generate.bay", "bay"),
    "chain": ("tamp.generate.chain", "chain"),
    "hanging": ("tamp.generate.hanging", "hanging"),
    "crossing": ("tamp.generate.crossing", "crossing"),
    "scale": ("tamp.generate.scale", "scale"),
    "needs-two": ("tamp.generate.needs_two", "needs_two"),
    "infeasible": ("tamp.generate.infeasible", "infeasible"),
}
"""Family name → (module, function) of its generator."""

MAX_ATTEMPTS = 40
"""Draws tried per problem before :class:`GenerationError`."""

MAX_PROBLEMS = 1000
"""Most problems of one run (``-n``). Each is written as it is made; a family takes from
well under a second (``ring``) to several seconds (``two-on-one``) per problem."""

MAX_CABLES = 100
"""Most cables of a generated problem (``--cables``), 2.5 times the largest shipped
``scale`` problem (40 cables, about 20 s to generate)."""


MAX_BAYS = 4
"""Most bays of a generated problem (``--bays``)."""

MAX_LINKS_PER_PAIR = 6
"""Most interlinks between two neighbouring cables (``--links-per-pair``)."""

MAX_INTERLINKS = 200
"""Most interlinks of a generated problem (``--interlinks``)."""

MAX_MANIPULATORS = 10
"""Most manipulators of a generated problem (``--manipulators``)."""

OPTION_FLAGS: dict[str, tuple[str, str, int, int]] = {
    "cables": ("--cables", "k", 1, MAX_CABLES),
    "bays": ("--bays", "b", 1, MAX_BAYS),
    "links_per_pair": ("--links-per-pair", "l", 1, MAX_LINKS_PER_PAIR),
    "interlinks": ("--interlinks", "i", 1, MAX_INTERLINKS),
    "manipulators": ("--manipulators", "m", 1, MAX_MANIPULATORS),
}
"""Field of :class:`Options` → (command-line flag, letter of the name suffix, least, most),
in the order of the name suffix and of the recorded command."""

ACCEPTED: dict[str, frozenset[str]] = {
    "bay": frozenset({"cables", "bays", "manipulators"}),
    "chain": frozenset({"cables", "bays", "links_per_pair", "manipulators"}),
    "hanging": frozenset({"cables"}),
    "crossing": frozenset({"cables"}),
    "scale": frozenset({"cables", "bays", "interlinks", "manipulators"}),
    "needs-two": frozenset(),
    "infeasible": frozenset(),
}
"""Family → the :class:`Options` fields it takes instead of its own draw; it refuses the
others (:func:`check_options`)."""


@dataclass(frozen=True, slots=True)
class Options:
    """Options of a generator run, each instead of the family's own draw (None: drawn):
    ``cables``; ``bays``; ``links_per_pair``, interlinks between each cable and the next
    (``chain``); ``interlinks``, the most interlinks in all (``scale``); ``manipulators``.
    A family takes only those :data:`ACCEPTED` names."""

    cables: int | None = None
    bays: int | None = None
    links_per_pair: int | None = None
    interlinks: int | None = None
    manipulators: int | None = None

    def given(self) -> list[tuple[str, int]]:
        """(field, value) of the options set, in :data:`OPTION_FLAGS` order."""
        values = ((name, getattr(self, name)) for name in OPTION_FLAGS)
        return [(name, value) for name, value in values if value is not None]

    def words(self) -> list[str]:
        """The command-line words of the options set (``--cables 5 --manipulators 4``)."""
        return [w for name, value in self.given() for w in (OPTION_FLAGS[name][0], str(value))]

    def suffix(self) -> str:
        """The problem-name suffix of the options set (``-k5-l2-m4``; empty when none)."""
        return "".join(f"-{OPTION_FLAGS[name][1]}{value}" for name, value in self.given())


def check_options(family: str, options: Options) -> None:
    """Raise :class:`GenerationError` naming the flag for an option outside its limits
    (:data:`OPTION_FLAGS`) or one ``family`` does not take (:data:`ACCEPTED`)."""
    for name, value in options.given():
        flag, _, low, high = OPTION_FLAGS[name]
        if not low <= value <= high:
            raise GenerationError(f"{flag} must be {low} to {high}, got {value}")
        if name not in ACCEPTED.get(family, frozenset()):
            raise GenerationError(f"{family} does not take {flag}; drop it")


@dataclass(slots=True)
class Draft:
    """What a family returns: the problem data, the drawn parameters and, when known by
    construction, the expected verdict ('feasible' / 'infeasible') with its reason."""

    problem: ProblemData
    parameters: dict[str, Any]
    expected: str | None = None
    reason: str | None = None


@dataclass(frozen=True, slots=True)
class Generated:
    """One generated problem: its family, seed, file data (with ``metadata``) and file name."""

    family: str
    seed: int
    data: dict[str, Any] = field(compare=False)
    options: Options = Options()

    @property
    def name(self) -> str:
        """The problem's name (also its file stem)."""
        return str(self.data["name"])

    @property
    def file_name(self) -> str:
        return f"{self.name}.yaml"

    @property
    def metadata(self) -> dict[str, Any]:
        return dict(self.data["metadata"])


Family = Callable[[random.Random, str, Options, int], Draft]
"""A family's generator: ``(rng, name, options, seed)``. Draws come from ``rng`` only; the
seed is given for the families whose structure is chosen by seed range (``needs-two``)."""


def family_function(family: str) -> Family:
    """The generator of ``family``; KeyError naming the known families if unknown."""
    if family not in FAMILIES:
        raise KeyError(f"unknown family {family!r}; choose from {', '.join(FAMILIES)}")
    module, name = FAMILIES[family]
    func: Family = getattr(importlib.import_module(module), name)
    return func


def problem_name(family: str, seed: int, options: Options = Options()) -> str:
    """The name (and file stem) of the problem of ``family`` for ``seed``: ``FAMILY-SEED``,
    then :meth:`Options.suffix` (``FAMILY-SEED-kK`` with ``options.cables`` K, ``-lL`` with
    ``links_per_pair`` L, …); known before the problem is made."""
    return f"{family}-{seed}{options.suffix()}"


def generate_problem(family: str, seed: int, options: Options = Options()) -> Generated:
    """The problem of ``family`` for ``seed``, named ``FAMILY-SEED`` (``FAMILY-SEED-kK``
    with ``options.cables`` K): it loads with ``load_problem`` (initial state checked) and
    carries its ``metadata``.

    Raises KeyError for an unknown family, :class:`GenerationError` for options outside
    their limits or the family refuses (:func:`check_options`) or when
    :data:`MAX_ATTEMPTS` draws all fail.
    """
    func = family_function(family)
    check_options(family, options)
    name = problem_name(family, seed, options)
    reasons = []
    for attempt in range(MAX_ATTEMPTS):
        rng = random.Random(f"dlotamp-generate:{family}:{seed}:{attempt}")
        try:
            draft = func(rng, name, options, seed)
            params = dict(sorted(draft.parameters.items()))
            if attempt:
                params["attempt"] = attempt
            metadata = {
                "family": family,
                "seed": seed,
                "parameters": params,
                "expected": draft.expected,
                "reason": draft.reason,
            }
            data = draft.problem.data(metadata)
            load(data)
        except Reject as exc:
            log.debug("%s attempt %d rejected: %s", name, attempt, exc)
            reasons.append(str(exc))
            continue
        return Generated(family, seed, data, options)
    raise GenerationError(
        f"{name}: no valid scenario in {MAX_ATTEMPTS} draws (last: {reasons[-1]})"
    )


def iter_problems(
    family: str, n: int, seed: int, options: Options = Options()
) -> Iterator[Generated]:
    """The ``n`` problems of ``family`` for seeds ``seed`` … ``seed + n - 1`` (see
    :func:`generate_problem`), made one at a time as the iterator is advanced. ValueError for
    ``n`` outside 1 … :data:`MAX_PROBLEMS` (raised at the call, before any is made)."""
    if not 1 <= n <= MAX_PROBLEMS:
        raise ValueError(f"n must be 1 to {MAX_PROBLEMS}, got {n}")
    return (generate_problem(family, seed + i, options) for i in range(n))


def generate_problems(
    family: str, n: int, seed: int, options: Options = Options()
) -> list[Generated]:
    """The list of :func:`iter_problems`; ValueError for ``n`` outside 1 …
    :data:`MAX_PROBLEMS`."""
    return list(iter_problems(family, n, seed, options))
