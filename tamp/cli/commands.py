"""The subcommands of ``dlotamp``: one ``cmd_*`` function each, ``(args) -> exit code``."""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from domain import InputError, load_plan, load_problem, validate_plan
from domain.initial import check_initial_state
from domain.margins import Margins
from domain.model import Problem
from domain.plan import Plan
from domain.state import InterlinkStatus, interlink_status
from tamp.cli.output import info, print_json, refuse_inputs, write_bytes, write_plan
from tamp.planning import PlanResult

EXIT_OK, EXIT_NEGATIVE, EXIT_BAD_INPUT = 0, 1, 2
EXIT_SIGINT, EXIT_BROKEN_PIPE, EXIT_SIGTERM = 130, 141, 143


def cmd_check(args: argparse.Namespace) -> int:
    """Load, validate and summarise a problem, with the initial geometry checks."""
    problem = load_problem(args.problem, geometry=False)
    links = interlink_status(problem, check_initial_state(problem).shapes)
    if args.json:
        print_json(check_data(problem, links))
        return EXIT_OK
    print(summary(problem))
    print("initial state: every segment slack, every interlink slack")
    for st in links:
        print(
            f"  {st.id}: distance {st.distance:.3f} m < limit {st.limit:.3f} m "
            f"(slack {st.limit - st.distance:.3f} m)"
        )
    return EXIT_OK


def summary(problem: Problem) -> str:
    """A readable summary of ``problem``: cables, manipulators, clamps, interlinks, goal."""
    lines = [
        f"problem {problem.name} ({problem.source})",
        f"  {len(problem.cables)} cables, {len(problem.manipulators)} manipulators, "
        f"{len(problem.clamps)} clamps, {len(problem.interlinks)} interlinks, "
        f"{len(problem.goal)} goal references",
    ]
    lines.append("cables:")
    for c in problem.cables:
        lines.append(
            f"  {c.id}: L={c.length:g} m, EI={c.bending_stiffness:g} N·m², "
            f"GJ={c.torsional_stiffness:g} N·m², w={c.weight:g} N/m; "
            f"{len(c.grip_points)} grips, {len(c.reference_points)} refs, "
            f"{len(c.supports)} supports"
        )
    lines.append("manipulators:")
    for m in problem.manipulators:
        reach = "unlimited reach" if m.reach is None else f"reach {m.reach.radius:g} m"
        lines.append(f"  {m.id}: at {[round(float(x), 3) for x in m.pose.position]}, {reach}")
    if problem.interlinks:
        lines.append("interlinks:")
    for link in problem.interlinks:
        a, b = link.ends
        lines.append(
            f"  {link.id}: {a.cable}@{a.s:g} -- {b.cable}@{b.s:g}, length {link.length:g} m"
        )
    return "\n".join(lines)


def check_data(problem: Problem, links: Sequence[InterlinkStatus]) -> dict[str, Any]:
    """``check --json``: counts; cables (length [m], EI and GJ [N·m²], w [N/m], grip and
    reference ids); manipulators (position [m], reach radius [m] or null); interlinks (ends,
    length, initial distance, limit = length − margin, slack = limit − distance [m])."""
    status = {st.id: st for st in links}
    return {
        "problem": problem.name,
        "source": problem.source,
        "counts": {
            "cables": len(problem.cables),
            "manipulators": len(problem.manipulators),
            "clamps": len(problem.clamps),
            "interlinks": len(problem.interlinks),
            "goal_references": len(problem.goal),
            "grip_points": sum(len(c.grip_points) for c in problem.cables),
            "reference_points": sum(len(c.reference_points) for c in problem.cables),
        },
        "cables": [
            {
                "id": c.id,
                "length": c.length,
                "bending_stiffness": c.bending_stiffness,
                "torsional_stiffness": c.torsional_stiffness,
                "weight": c.weight,
                "grip_points": [g.id for g in c.grip_points],
                "reference_points": [r.id for r in c.reference_points],
                "supports": len(c.supports),
            }
            for c in problem.cables
        ],
        "manipulators": [
            {
                "id": m.id,
                "position": m.pose.position,
                "reach": None if m.reach is None else m.reach.radius,
            }
            for m in problem.manipulators
        ],
        "interlinks": [
            {
                "id": link.id,
                "between": [{"cable": end.cable, "s": end.s} for end in link.ends],
                "length": link.length,
                "distance": status[link.id].distance,
                "limit": status[link.id].limit,
                "slack": status[link.id].limit - status[link.id].distance,
            }
            for link in problem.interlinks
        ],
    }


def cmd_validate(args: argparse.Namespace) -> int:
    """Validate a plan; print the report (or JSON with --json)."""
    problem = load_problem(args.problem)
    plan = _read_plan(problem, args.plan)
    report = validate_plan(problem, plan, motion_samples=args.motion_samples, source=args.plan)
    robust = _robust_report(args, problem, plan) if args.robust else None
    if args.json:
        data = report.to_data()
        if robust is not None:
            data["robust"] = robust.to_data()
        print_json(data)
    else:
        verdict = "valid" if report.valid else f"INVALID ({len(report.violations)} violations)"
        print(f"plan {args.plan} for {problem.name}: {verdict}")
        print(
            f"  {report.stats['action_sets']} action sets, {report.stats['actions']} actions, "
            f"{report.stats['shape_solves']} shape solves, {report.stats['time_s']:.3f} s"
        )
        for v in report.violations:
            print(f"  {v}")
        print(f"  margins ({_MARGINS_NOTE}):")
        for m in report.margins:
            print(f"    {margin_line(m)}")
        if robust is not None:
            from tamp.cli.robust import robust_lines

            print("\n".join(robust_lines(robust)))
    ok = report.valid and (robust is None or robust.robust)
    return EXIT_OK if ok else EXIT_NEGATIVE


def _robust_report(args: argparse.Namespace, problem: Problem, plan: Plan) -> Any:
    """``validate --robust``: the plan replayed on the problem's ensemble."""
    from tamp.cli.robust import describe_uncertainty, uncertainty_of
    from tamp.robust import robust_validate

    u, default = uncertainty_of(problem)
    info(
        args,
        f"robust validation: {describe_uncertainty(u)}"
        + (" (no uncertainty block: the default)" if default else "")
        + f", {args.members} samples, seed {args.seed}",
    )
    return robust_validate(
        problem,
        plan,
        uncertainty=u,
        members=args.members,
        seed=args.seed,
        jobs=args.robust_jobs,
        motion_samples=args.motion_samples,
    )


_MARGINS_NOTE = "smallest interlink slack = length - distance, largest chord / arc"


def margin_line(m: Margins) -> str:
    """One state's margins as text: 'set 2: slack 0.041 m (L1), chord/arc 0.912 (c1 [0, 1.5])'."""
    where = "initial" if m.step < 0 else f"set {m.step}"
    slack = "no interlinks" if m.slack is None else f"slack {m.slack:.3f} m ({m.interlink})"
    if m.chord_ratio is None or m.segment is None:
        chord = "no piece held at both ends"
    else:
        a, b = m.segment
        chord = f"chord/arc {m.chord_ratio:.3f} ({m.cable} [{a:g}, {b:g}])"
    return f"{where}: {slack}, {chord}"


def _read_plan(problem: Problem, path: str) -> Plan:
    """The plan file at ``path``: JSON / YAML (docs/format.md), or a PDDL plan of the symbolic
    domain (``.pddl``, or text of ``(operator args)`` lines such as Fast Downward's
    ``sas_plan``) mapped to action sets by the operator table."""
    from domain.symbolic.plan_text import is_pddl_plan_file

    if not is_pddl_plan_file(path):
        return load_plan(path)
    from tamp.symbolic.action_sets import load_pddl_plan

    return load_pddl_plan(problem, path)


def _pddl_plan_text(problem: Problem, result: PlanResult, planner: str) -> str:
    """``plan --format pddl``: the symbolic plan of ``result`` as PDDL plan text: the
    symbolic planners' own, or the steps another planner's action sets realise
    (:func:`tamp.symbolic.action_sets.plan_steps_of`); InputError naming ``--format`` when
    the plan's sets are outside the symbolic abstraction."""
    from domain.symbolic.operators import Step
    from domain.symbolic.plan_text import format_pddl_plan
    from tamp.symbolic.action_sets import plan_steps_of

    assert result.plan is not None
    if "symbolic_plan" in result.stats:
        steps = tuple(
            Step.of(op, ids)
            for op, *ids in (line.strip("()").split() for line in result.stats["symbolic_plan"])
        )
    else:
        found = plan_steps_of(problem, result.plan)
        if isinstance(found, str):
            raise InputError(
                "--format", "", f"pddl: the {planner} plan has no symbolic steps: {found}"
            )
        steps = found
    head = f"plan of {problem.name} by {planner}: {len(result.plan.action_sets)} action sets"
    return format_pddl_plan(problem, steps, head)


def cmd_plan(args: argparse.Namespace) -> int:
    """Plan, validate the plan, write the plan file, print a summary (or JSON)."""
    from tamp.planner import PlannerConfig, plan

    suffix = ".plan.pddl" if args.format == "pddl" else ".plan.json"
    out = Path(args.output or Path("out") / f"{Path(args.problem).stem}{suffix}")
    refuse_inputs([out], [("problem", args.problem)])
    problem = load_problem(args.problem)
    config = PlannerConfig(
        time_limit_s=args.time_limit,
        seed=args.seed,
        trace=args.trace,
        optimize=args.optimize,
        decompose=args.decompose,
        motion_samples=args.motion_samples,
    )
    info(args, f"planning {problem.name} with {args.planner} (time limit {args.time_limit:g} s)")
    robust = None
    if args.robust or args.margin:
        from tamp.cli.robust import plan_robustly

        result, robust = plan_robustly(args, problem, config)
    else:
        result = plan(problem, planner=args.planner, config=config)
    samples = args.motion_samples or 0
    report = (
        None if result.plan is None else validate_plan(problem, result.plan, motion_samples=samples)
    )
    if result.plan is not None and args.format == "pddl":
        write_bytes(out, _pddl_plan_text(problem, result, args.planner).encode())
    elif result.plan is not None:
        write_plan(result.plan, out)
    if args.json:
        print_json(
            {
                "problem": problem.name,
                "source": args.problem,
                "planner": args.planner,
                "status": result.status.value,
                "answer": result.answer.value,
                "proof": None if result.proof is None else result.proof.value,
                "reason": result.reason,
                "lower_bound": result.stats.get("lower_bound"),
                "gap": result.stats.get("gap"),
                "plan": None if result.plan is None else str(out),
                "action_sets": 0 if result.plan is None else len(result.plan.action_sets),
                "actions": 0 if result.plan is None else result.plan.n_actions,
                "stats": result.stats,
                "validator": None if report is None else report.to_data(),
                "robust": None if robust is None else robust.to_data(),
                "trace": list(result.trace),
            }
        )
    else:
        for line in result.trace:
            print(f"  | {line}")
        stats = ", ".join(
            f"{k}={v}" for k, v in result.stats.items() if not isinstance(v, (dict, list))
        )
        if result.plan is None or report is None:
            print(
                f"no plan found for {problem.name} ({result.status.value}, "
                f"{result.answer.value}): {result.reason}"
            )
        else:
            verdict = "valid" if report.valid else f"INVALID ({len(report.violations)} violations)"
            bound = ""
            if "lower_bound" in result.stats:
                bound = (
                    f" (lower bound {result.stats['lower_bound']}, gap {result.stats['gap']}: "
                    f"{result.answer.value})"
                )
            print(
                f"plan for {problem.name}: {len(result.plan.action_sets)} action sets{bound}, "
                f"{result.plan.n_actions} actions; validator: {verdict}; written to {out}"
            )
        print(f"  {stats}")
        for v in report.violations if report is not None else ():
            print(f"  {v}")
        if report is not None and args.margin:
            worst = min((m.slack for m in report.margins if m.slack is not None), default=None)
            if worst is not None:
                print(f"  smallest slack {worst:.3f} m (asked for >= {args.margin:g} m)")
        if robust is not None:
            from tamp.cli.robust import robust_lines

            print("\n".join(robust_lines(robust)))
    ok = report is not None and report.valid and (robust is None or robust.robust)
    return EXIT_OK if ok else EXIT_NEGATIVE


def cmd_render(args: argparse.Namespace) -> int:
    """Render the initial state, a plan's final state / step, or a plan's animation."""
    from domain.render import output_paths, render_outputs

    # a problem whose initial state is infeasible can still be drawn (its taut link in red)
    problem = load_problem(args.problem, geometry=False)
    plan = load_plan(args.plan) if args.plan else None
    inputs = [("problem", args.problem)] + ([("plan", args.plan)] if args.plan else [])
    if args.schedule:
        return _render_schedule(args, problem, plan, inputs)
    refuse_inputs(output_paths(args.output, plan is not None), inputs)
    outputs = render_outputs(problem, plan, args.output, args.step, source=args.plan or "<plan>")
    for path, data in outputs:
        write_bytes(path, data)
        print(f"wrote {path}")
    return EXIT_OK


def _render_schedule(
    args: argparse.Namespace, problem: Problem, plan: Plan | None, inputs: list[tuple[str, str]]
) -> int:
    """``render --schedule``: the plan's schedule chart as one PNG."""
    from domain.render.schedule import schedule_png
    from domain.validate import check_plan_ids

    if plan is None:
        raise InputError("--schedule", "", "a schedule needs a plan: give PLAN after PROBLEM")
    out = Path(args.output)
    if out.suffix.lower() not in ("", ".png"):
        raise InputError(str(out), "", f"a schedule is a .png, not {out.suffix!r}")
    if args.step is not None:
        raise InputError("--step", "", "--step draws a state; a schedule shows every set")
    out = out.with_suffix(".png")
    refuse_inputs([out], inputs)
    check_plan_ids(problem, plan, args.plan)
    write_bytes(out, schedule_png(problem, plan))
    print(f"wrote {out}")
    return EXIT_OK


def cmd_pddl(args: argparse.Namespace) -> int:
    """Write the symbolic domain and problem as PDDL."""
    from tamp.planning import PlannerConfig
    from tamp.symbolic.certify import export_pddl
    from tamp.symbolic.rules import heuristic_oracle

    out = Path(args.output)
    refuse_inputs([out / "domain.pddl", out / "problem.pddl"], [("problem", args.problem)])
    problem = load_problem(args.problem)
    info(args, f"certifying the geometric facts of {problem.name}")
    # the oracle of --planner fd, so the files hold the facts (chains, targets) FD needs
    oracle = heuristic_oracle(problem, PlannerConfig())
    for path in export_pddl(problem, out, oracle):
        print(f"wrote {path}")
    return EXIT_OK
