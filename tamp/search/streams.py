"""The search's samplers declared as streams (PDDLStream's ``language/stream.py``, apart from
the algorithms in :mod:`tamp.search.samplers`): what each takes, what it proposes and what
the oracle certifies about a set that carries its output.

A sampler proposes; only the oracle certifies. The fact is certified for the candidate set
the output goes into, by :meth:`tamp.search.oracle.Oracle.judge` (the validator's
``apply_set`` and state checks, with motion samples), never for the output alone.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from tamp.search import samplers


@dataclass(frozen=True, slots=True)
class Sampler:
    """A sampler: its ``name`` (the label of the actions it proposes), whether it runs when
    a node is expanded (``static``) or when the oracle rejects a set (``repair``, evaluated
    in the state the rejected set reached), its ``inputs`` and ``outputs`` (name: meaning),
    the ``fact`` the oracle certifies of a set carrying its output, the ``options`` of
    :class:`~tamp.search.options.SearchOptions` that discretise it and its ``function``."""

    name: str
    when: str
    inputs: tuple[str, ...]
    outputs: tuple[str, ...]
    fact: str
    options: tuple[str, ...]
    function: Callable[..., Any]


SAMPLERS: tuple[Sampler, ...] = (
    Sampler(
        "line",
        "static",
        ("pose: the held grip's pose", "clamp: the pose of the clamp of its reference"),
        ("pose: a fraction of the straight line from pose to clamp",),
        "reposition(m, pose) with the rest of the set leaves every interlink and cable slack",
        ("line_fractions",),
        samplers.line_poses,
    ),
    Sampler(
        "lift",
        "static",
        ("state", "cable, s: the held grip", "pose: its pose"),
        ("pose: the grip raised by a fraction of the vertical play of a near-taut interlink",),
        "reposition(m, pose) with the rest of the set leaves every interlink and cable slack",
        ("lift_fractions",),
        samplers.lift_poses,
    ),
    Sampler(
        "partner",
        "repair",
        ("reached: the rejected set's state", "m: a holding manipulator", "links: taut ones"),
        ("pose: m's grip moved by the mean displacement to the links' lift targets",),
        "the rejected set with reposition(m, pose) added leaves every interlink slack",
        (),
        samplers.partner_pose,
    ),
    Sampler(
        "control-law",
        "repair",
        ("state", "others: the rest of the set", "movers: manipulator -> its taut links"),
        ("set: others + the repositions of paper Algorithm 5 (eq. 22)",),
        "the set leaves every interlink and cable slack",
        (),
        samplers.control_law_set,
    ),
)
"""Every sampler of the search, in the order docs/tamp-search.md lists them."""
