"""Eager certification: every candidate fact of a problem judged by the oracle, and the
PDDL files of ``dlotamp pddl`` with the facts that hold.

PDDLStream's incremental algorithm: the candidates (:func:`all_candidates`) are the domain's
(:func:`domain.symbolic.candidates.candidate_certificates`) plus the reference chains the
oracle orders; :func:`certified_facts` keeps those the oracle certifies.
"""

from __future__ import annotations

from pathlib import Path

from domain.model import Problem
from domain.progress import stage
from domain.symbolic.candidates import candidate_certificates
from domain.symbolic.pddl import write_pddl
from domain.symbolic.streams import Certificate
from tamp.symbolic.oracle import GeometricOracle


def all_candidates(problem: Problem, oracle: GeometricOracle) -> tuple[Certificate, ...]:
    """:func:`candidate_certificates` plus the reference-chain facts of every grip that may
    be lifted beside a neighbour (:meth:`GeometricOracle.chain_certificates`), sorted.

    The chains need the oracle (they are ordered by replaying them); computing them costs
    the lifting replays and one replay per chain step, memoised in ``oracle``, reported as
    the progress stage "ordering reference chains". Once ``oracle.stopped()`` the result is
    partial and unsorted (the caller, whose deadline it is, must check).
    """
    base = candidate_certificates(problem, oracle.stop)
    if oracle.stopped():
        return base
    grips = sorted({c.args[1] for c in base if c.stream == "safe_lifting"})
    chained: set[Certificate] = set()
    with stage("ordering reference chains", total=len(grips)) as advance:
        for g in grips:
            if oracle.stopped():
                return (*base, *chained)
            chained.update(oracle.chain_certificates(g))
            advance()
    return tuple(sorted({*base, *chained}))


def certified_facts(
    problem: Problem, oracle: GeometricOracle | None = None
) -> tuple[Certificate, ...]:
    """Every candidate certificate of ``problem`` that ``oracle`` certifies (default: a
    :class:`GeometricOracle` without rules, which has no reference chains).

    Costs one representative replay per geometric candidate (memoised in ``oracle``),
    reported as the progress stage "certifying N facts".
    """
    oracle = oracle if oracle is not None else GeometricOracle(problem)
    candidates = all_candidates(problem, oracle)
    held = []
    with stage(f"certifying {len(candidates)} facts", total=len(candidates)) as advance:
        for cert in candidates:
            if oracle.certify(cert).holds:
                held.append(cert)
            advance()
    return tuple(held)


def export_pddl(
    problem: Problem, directory: str | Path, oracle: GeometricOracle | None = None
) -> tuple[Path, Path]:
    """Certify every candidate with ``oracle`` (:func:`certified_facts`) and write
    ``directory/domain.pddl`` and ``directory/problem.pddl`` with the facts that hold
    (:func:`domain.symbolic.pddl.write_pddl`). Returns (domain path, problem path); raises
    :class:`~domain.errors.InputError` naming the file when it cannot be written."""
    return write_pddl(problem, directory, certified_facts(problem, oracle))
