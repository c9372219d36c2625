"""The id indexes a Problem builds when it is made (domain.model.Lookup) answer as the
scans of its tuples would, survive pickling and follow dataclasses.replace."""

from __future__ import annotations

import pickle
from dataclasses import replace
from pathlib import Path

import pytest

from domain.problem_io import load_problem

PROBLEMS = sorted(Path(__file__).parent.parent.joinpath("problems").glob("*.yaml"))


@pytest.mark.parametrize("path", PROBLEMS, ids=lambda p: p.stem)
def test_the_indexes_answer_as_the_scans(path: Path) -> None:
    prob = load_problem(path)
    for c in prob.cables:
        assert prob.cable(c.id) is c
        assert prob.interlinks_of(c.id) == tuple(
            link for link in prob.interlinks if any(e.cable == c.id for e in link.ends)
        )
        for g in c.grip_points:
            assert prob.grip_owner(g.id) == (c, g)
        for r in c.reference_points:
            assert prob.reference_owner(r.id) == (c, r)
            first = next(
                (cc, rr) for cc in prob.cables for rr in cc.reference_points if rr.clamp == r.clamp
            )
            assert prob.clamp_owner(r.clamp) == first
    for k in prob.clamps:
        assert prob.clamp(k.id) is k
    for m in prob.manipulators:
        assert prob.manipulator(m.id) is m
    for link in prob.interlinks:
        assert prob.interlink(link.id) is link
    with pytest.raises(KeyError):
        prob.cable("no-such-cable")
    with pytest.raises(KeyError):
        prob.grip_owner("no-such-grip")


def test_the_indexes_pickle_and_follow_replace() -> None:
    prob = load_problem(PROBLEMS[0])
    back = pickle.loads(pickle.dumps(prob))
    assert back == prob
    assert back.cable(prob.cables[0].id) == prob.cables[0]
    fewer = replace(prob, cables=prob.cables[1:])
    with pytest.raises(KeyError):
        fewer.cable(prob.cables[0].id)
    assert fewer.cable(prob.cables[-1].id) == prob.cables[-1]


def test_a_repeated_id_finds_the_first_as_a_scan_would() -> None:
    prob = load_problem(PROBLEMS[0])
    twice = replace(prob, clamps=(prob.clamps[0], replace(prob.clamps[1], id=prob.clamps[0].id)))
    assert twice.clamp(prob.clamps[0].id) is twice.clamps[0]
