"""``dlotamp simulate PROBLEM PLAN [-o DIR] [--elements N] [--speed V] [--json]``: execute a
plan in MuJoCo (docs/simulation.md). Exit 0 valid in the sim, 1 invalid, 2 bad input
(MuJoCo missing included: the message gives the install line)."""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from domain import load_problem, validate_plan
from tamp.cli.output import info, int_between, print_json, refuse_inputs, writing

EXIT_OK, EXIT_NEGATIVE, EXIT_BAD_INPUT = 0, 1, 2
MAX_ELEMENTS = 1000
MAX_SPEED = 10.0


def _speed(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not 0 < value <= MAX_SPEED:
        raise argparse.ArgumentTypeError(f"must be in (0, {MAX_SPEED:g}] m/s, got {text}")
    return value


def setup_simulate(p: argparse.ArgumentParser) -> None:
    """The arguments of ``simulate``."""
    from tamp.sim import DEFAULT_ELEMENTS, DEFAULT_SPEED

    p.add_argument("problem")
    p.add_argument("plan")
    p.add_argument(
        "-o",
        "--output",
        metavar="DIR",
        help="write DIR/simulation.json, DIR/interlinks.png, DIR/scene.xml, DIR/frames/",
    )
    p.add_argument(
        "--elements",
        type=int_between(2, MAX_ELEMENTS),
        default=DEFAULT_ELEMENTS,
        metavar="N",
        help=f"elements per cable at least (default {DEFAULT_ELEMENTS}; more where that puts "
        "the welds on element centres)",
    )
    p.add_argument(
        "--speed",
        type=_speed,
        default=DEFAULT_SPEED,
        metavar="V",
        help=f"peak speed of every motion [m/s] (default {DEFAULT_SPEED:g})",
    )
    p.add_argument(
        "--stop-at-first",
        action="store_true",
        help="end the run at the first violation the sim finds (fail fast)",
    )
    p.add_argument("--json", action="store_true", help="print the report as one JSON document")


def cmd_simulate(args: argparse.Namespace) -> int:
    """Validate, then simulate; print the per-set table (or JSON)."""
    from tamp.cli.commands import _read_plan

    problem = load_problem(args.problem)
    plan = _read_plan(problem, args.plan)
    out = Path(args.output) if args.output else None
    if out is not None:
        refuse_inputs([out], [("problem", args.problem), ("plan", args.plan)])
        os.environ.setdefault("MUJOCO_GL", "egl")  # before MuJoCo is imported
    from tamp.sim import MujocoMissing, require_mujoco

    try:
        require_mujoco()
    except MujocoMissing as exc:
        print(f"dlotamp: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    from tamp.sim.output import FrameWriter, write_outputs
    from tamp.sim.run import SimOptions, simulate_plan
    from tamp.sim.scene import build_scene

    report = validate_plan(problem, plan, source=args.plan)
    frames = FrameWriter(out, problem, report) if out is not None else None
    opts = SimOptions(elements=args.elements, speed=args.speed, stop_at_first=args.stop_at_first)
    try:
        sim = simulate_plan(problem, plan, opts, report=report, on_set_end=frames)
    finally:
        if frames is not None:
            frames.close()
    data = sim.to_data()
    if frames is not None:
        data["frames"] = {"renderer": frames.backend, "files": [p.name for p in frames.files]}
    if out is not None:
        with writing(out):
            write_outputs(out, sim, data, build_scene(problem, args.elements).xml)
        info(
            args,
            f"wrote {out}/simulation.json, interlinks.png, scene.xml, frames/ "
            f"({frames.backend if frames else ''})",
        )
    if args.json:
        print_json(data)
    else:
        print(table(sim))
    return EXIT_OK if sim.valid else EXIT_NEGATIVE


def _counts(settings: dict[str, object]) -> str:
    counts = settings.get("cable_elements")
    if not isinstance(counts, dict) or not counts:
        return str(settings.get("elements"))
    lo, hi = min(counts.values()), max(counts.values())
    return f"{lo}" if lo == hi else f"{lo}-{hi}"


def table(sim: object) -> str:
    """The per-set table of a :class:`~tamp.sim.report.SimReport`."""
    from tamp.sim.report import SimReport

    assert isinstance(sim, SimReport)
    agree = "agrees" if sim.agrees else "DISAGREES"
    head = (
        f"simulate {sim.problem}: {sim.status.value.upper()} in MuJoCo; validator "
        f"{'valid' if sim.validator_valid else 'INVALID'} ({agree}); "
        f"{_counts(sim.settings)} elements/cable, speed {sim.settings['speed']:g} m/s, "
        f"{sim.wall_s:.1f} s"
    )
    lines = [
        head,
        "  set  worst interlink d/l (sim max | sim end | validator)   "
        "max chord/arc (sim | validator)   centreline diff [m]",
    ]
    for row in sim.sets:
        worst = max(row.links, key=lambda r: r.max_ratio, default=None)
        link = (
            f"{worst.id} {worst.max_ratio:.3f} | {worst.end_distance / worst.limit:.3f} | "
            f"{worst.validator_distance / worst.limit:.3f}"
            if worst is not None
            else "-"
        )
        cab = max(row.cables, key=lambda c: c.max_chord_ratio)
        diff = max(c.centreline_diff for c in row.cables)
        name = "init" if row.index < 0 else str(row.index)
        lines.append(
            f"  {name:>4}  {link:<44} {cab.id} {cab.max_chord_ratio:.3f} | "
            f"{cab.validator_chord_ratio:.3f}   {diff:.4f}   {row.label}"
        )
    for e in sim.events:
        where = "end of plan" if e.step is None else f"set {e.step}"
        lines.append(f"  {where}: {e.kind.value}: {e.message}")
    return "\n".join(lines)
