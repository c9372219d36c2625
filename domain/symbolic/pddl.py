"""PDDL export of the symbolic domain (``dlotamp pddl PROBLEM -o DIR``) through UP's writer.

The files stand alone: pure STRIPS with typing, every geometric certificate written as a
static fact, so Fast Downward, pyperplan or any PDDL validator read them without dlotamp.
Which certificates hold is the planner's oracle's to say
(:func:`tamp.symbolic.certify.export_pddl` certifies and writes).
"""

from __future__ import annotations

import logging
from collections.abc import Iterable
from pathlib import Path

from unified_planning.io import PDDLWriter

from domain.atomic import write_text_atomic
from domain.errors import InputError
from domain.model import Problem
from domain.progress import stage
from domain.symbolic.model import build_up_problem
from domain.symbolic.streams import Certificate

log = logging.getLogger(__name__)


def write_pddl(
    problem: Problem, directory: str | Path, facts: Iterable[Certificate]
) -> tuple[Path, Path]:
    """Write ``directory/domain.pddl`` and ``directory/problem.pddl`` for ``problem`` with
    ``facts`` as its certified facts.

    Each file is written atomically (replaced whole or left as it was). Returns (domain
    path, problem path). Raises :class:`InputError` naming the file when the directory
    cannot be created or written.
    """
    out = Path(directory)
    chosen = tuple(facts)
    with stage("writing PDDL"):
        writer = PDDLWriter(build_up_problem(problem, chosen))
        texts = writer.get_domain(), writer.get_problem()
    domain_path, problem_path = out / "domain.pddl", out / "problem.pddl"
    try:
        out.mkdir(parents=True, exist_ok=True)
        write_text_atomic(domain_path, texts[0])
        write_text_atomic(problem_path, texts[1])
    except OSError as exc:
        where = str(exc.filename or out)
        raise InputError(where, "", f"cannot write PDDL: {exc.strerror or exc}") from exc
    log.info("wrote %s and %s with %d certified facts", domain_path, problem_path, len(chosen))
    return domain_path, problem_path
