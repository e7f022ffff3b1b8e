"""The ``pregrasp`` command line. Bad input prints one message and exits 2, without a traceback."""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from rich.console import Console
from rich.table import Table

from .errors import (
    BenchmarkError,
    BenchmarkInterrupted,
    PregraspInputError,
    check_interrupt,
    clear_sigint,
    note_sigint,
    on_sigint,
    sigint_seen,
)
from .io import FULL, dumps_json

console = Console()


def _cmd_scenes_list(args) -> int:
    from .scene.scene import load_scene, shipped_scenes

    for p in shipped_scenes():
        s = load_scene(p)
        print(
            f"{s.name}\t{s.obj.kind}\t{s.robot.name}/{s.arm}\t{len(s.obstacles)} obstacles\t{s.description}"
        )
    return 0


def _cmd_scenes_show(args) -> int:
    from .scene.scene import load_scene

    s = load_scene(args.scene)
    if args.figure:
        check_output(args.figure, "--figure")
    if args.reach:
        check_output(args.reach, "--reach")
        if s.obj.kind != "book":
            raise PregraspInputError(
                s.source, "object.type", f"is {s.obj.kind!r}", "a book (--reach draws S)"
            )
    t = Table(title=f"scene {s.name}  ({s.source})", show_header=False)
    t.add_row("description", s.description)
    t.add_row(
        "robot",
        f"{s.robot.name}, arm {s.arm}, {s.chain().dof} joints, {len(s.chain().sphere_names)} spheres",
    )
    t.add_row("table", f"{s.table.size[0]:g} x {s.table.size[1]:g} m top at z = {s.table.height:g} m")
    t.add_row("obstacles", ", ".join(o.name for o in s.obstacles) or "none")
    t.add_row("bookshelf", "yes" if s.shelf is not None else "no")
    x, y, th = s.obj.start
    t.add_row(
        "object",
        f"{s.obj.kind}, {s.obj.mass:g} kg, start (x, y, theta) = ({x:g} m, {y:g} m, {th:g} rad)",
    )
    t.add_row("goal", s.goal.kind)
    console.print(t)
    console.print("[green]valid[/green]")
    if args.figure:
        from .viz.topview import scene_figure

        print(f"figure: {scene_figure(s, args.figure)}")
    if args.reach:
        return _show_reach(s, args.reach)
    return 0


def _show_reach(s, out) -> int:
    """``scenes show --reach``: S and the push-reachable region drawn, the claim printed; exit 1
    when the scene is infeasible (or its task cannot be built)."""
    from .planners.result import StageError
    from .tasks import task_for
    from .viz.push import reach_figure

    if s.obj.kind != "book":
        raise PregraspInputError(s.source, "object.type", f"is {s.obj.kind!r}", "a book (--reach draws S)")
    try:
        task = task_for(s)  # the arm that grasps: the scene's, or one that reaches the goal and S
    except StageError as e:
        claim = "infeasible" if e.evidence is not None else "no task"
        print(f"{claim}: {e.reason} (nothing to draw: the push field has no pose but the start)")
        return 1
    _print_arms(task.arms_tried)
    S = task.start_set
    ev = S.evidence(s.obj.start)
    why = ", ".join(f"{n} by {w}" for w, n in ev["refused"].items() if n) or "none"
    print(f"S: {len(S.poses)} of {S.sampled} (edge pose, grasp) pairs (refused: {why})")
    for g in task.grasps:
        n = int((S.grasp == g.index).sum())
        turned = ", turned over" if g.turned else ""
        print(f"  grasp {g.index} ({g.offset * 100:+.0f} cm along the spine{turned}): {n} poses of S")
    for r in getattr(task, "grasp_refused", []):
        print(f"  grasp {r['index']}: no goal ({r['reason']})")
    claim = task.infeasibility()
    print(f"infeasible: {claim['reason']}" if claim else "no infeasibility claim: a plan may exist")
    print(f"reach figure: {reach_figure(task, out)}")
    return 1 if claim else 0


def _cmd_push(args) -> int:
    import numpy as np

    from .push.planner import PushPlanner
    from .scene.scene import load_scene
    from .viz.push import push_figure

    s = load_scene(args.scene)
    if args.figure:
        check_output(args.figure, "--figure")
    target = np.array(args.to, float)
    if args.follow:  # the pushing arm plans use: every posture checked against the scene and book
        from .tasks import BookTask

        if args.no_arm:
            expected = "one of them (the arm follows the arm-aware lattice)"
            raise PregraspInputError(None, "--no-arm", "is given with --follow", expected)
        if s.obj.kind != "book":
            raise PregraspInputError(
                s.source, "object.type", f"is {s.obj.kind!r}", "a book (pushes are a book's)"
            )
        task = BookTask(s)
        r = task.push.plan(target, follow=task.follow_push)
    else:
        r = PushPlanner(s, arm_aware=not args.no_arm).plan(target)
    if r.success:
        p = r.path
        print(
            f"push path: {p.cost:.3f} m, {len(p.poses)} poses, {len(p.switches)} side switches, "
            f"sides used {sorted(set(p.sides.tolist()))}"
        )
        if r.arm is not None:
            print(
                f"arm follows it: {len(r.arm.q)} configurations, "
                f"{len(r.arm.replacements)} hand re-placements, "
                f"{r.replans} re-plans"
            )
    else:
        print(f"push planning failed: {r.status}: {r.reason}")
    if args.figure and r.field is not None:
        print(f"figure: {push_figure(s, r.field, r.path, args.figure, target=target)}")
    return 0 if r.success else 1


def _cmd_scenes_generate(args) -> int:
    from .experiments.generate import SETTINGS, claims, generate

    check_output(args.out, "--out", directory=True)
    paths = generate(args.out, args.count, args.seed, args.settings or SETTINGS)
    if args.no_claims:
        for p in paths:
            print(p)
        return 0
    said = claims(paths)
    for p in paths:
        print(f"{p}: {said[str(p)]}")
    n = sum(v.startswith("infeasible") for v in said.values())
    print(f"{len(paths)} scenes, {n} infeasible (their evidence: pregrasp scenes show SCENE --reach fig.png)")
    return 0


def _check_seed_planner(name: str) -> None:
    """PregraspInputError (exit 2) for a seed planner that is neither straight, auto nor OMPL's."""
    from .pipeline import SEED_PLANNERS, ompl_planner

    if name not in SEED_PLANNERS:
        ompl_planner(name)


def _task_or_failure(s, algorithm: str):
    """The scene's task (an object type without one, or an algorithm the task does not offer, is
    refused: exit 2, nothing written), or None when building it failed at a planning stage (the
    plan then reports that stage)."""
    from .planners.result import StageError
    from .tasks import TASK_TYPES, task_for
    from .tasks.facts import load_facts

    if s.obj.kind not in TASK_TYPES:
        raise PregraspInputError(
            s.source, "object.type", f"is {s.obj.kind!r}", "one of " + ", ".join(TASK_TYPES)
        )
    facts = load_facts(s.obj.kind)
    if algorithm not in facts.algorithms:
        raise PregraspInputError(
            facts.source,
            "algorithms",
            f"do not include {algorithm!r} (--algorithm)",
            "one of " + ", ".join(facts.algorithms),
        )
    try:
        return task_for(s)
    except StageError:
        return None


def _cmd_plan(args) -> int:
    from .pipeline import plan
    from .planners.files import write_plan
    from .scene.scene import load_scene

    _check_seed_planner(args.seed_planner)
    check_output(args.out, "--out")
    if args.figure:
        check_output(args.figure, "--figure")
    if args.video:
        check_output(args.video, "--video")
    s = load_scene(args.scene)
    task = _task_or_failure(s, args.algorithm)
    r = plan(
        task or s, algorithm=args.algorithm, alpha=args.alpha, seed=args.seed, seed_planner=args.seed_planner
    )
    _print_plan(r)
    for p in write_plan(r, args.out, scene=s):
        print(f"wrote {p}")
    if args.video and r.success:
        from .sim.run import simulate, video_environment

        video_environment()
        print(f"{_physics_summary(simulate(args.out, video=args.video))}; wrote {args.video}")
    elif args.video:
        print("no video: the plan failed (only a whole motion can be simulated)")
    if args.figure and task is not None:
        from .viz.plan import plan_figure

        print(f"figure: {plan_figure(task, r, args.figure)}")
    return 0 if r.success else 1


def _cmd_view(args) -> int:
    from .viz.viewer import serve

    serve(args.plan, host=args.host, port=args.port)
    return 0


def _physics_summary(rep: dict) -> str:
    f = rep["final"]
    held = {
        "friction": "held by the fingers' friction",
        "weld": "welded to the hand",
        "fixed": "in a fixed gripper",
    }
    slip = rep.get("slip")
    return (
        f"physics (MuJoCo, the object {held[rep['grasp']]}"
        + ("" if not slip else f", slipping {slip['mm']:.1f} mm / {slip['deg']:.1f} deg in the hand")
        + f"): the object ends {f['object_error_cm']:.2f} cm, {f['object_error_deg']:.2f} deg "
        f"from the goal ({rep['goal']}): {'reached' if f['in_goal'] else 'NOT reached'}"
    )


def _cmd_export(args) -> int:
    from .export import write_ros2_bag

    out = write_ros2_bag(args.plan, args.ros2_bag)
    print(f"wrote {out} (rosbag2, MCAP): play it with: ros2 bag play {out}")
    return 0


def _cmd_simulate(args) -> int:
    from .sim.run import simulate, video_environment

    for path, option in ((args.report, "--report"), (args.video, "--video")):
        if path:
            check_output(path, option)
    video_environment()
    r = simulate(args.plan, video=args.video, closed_loop=not args.open_loop, weld=args.weld)
    for rp in r["replans"]:
        print(
            f"re-plan at {rp['t_s']:.1f} s: the book {rp['error_cm']:.2f} cm, {rp['error_deg']:.2f} deg "
            f"off the plan; {rp['status']}"
            + (f" ({rp['pushes']} push runs)" if rp["status"] != "failed" else f": {rp['reason']}")
        )
    for s in r["segments"]:
        bad = "; ".join(
            f"{c['a']}-{c['b']} {c['depth_mm']:.1f} mm at {c['t']:.1f} s" for c in s["unexpected_contacts"]
        )
        print(
            f"{s['label']:>9} ends at {s['t_end_s']:7.2f} s: object {s['object_error_cm']:.2f} cm, "
            f"{s['object_error_deg']:.2f} deg from the plan"
            + (
                ""
                if s["slip_mm"] is None
                else f", {s['slip_mm']:.1f} mm / {s['slip_deg']:.1f} deg in the hand"
            )
            + (f"; unexpected contacts: {bad}" if bad else "")
        )
    print(
        f"{_physics_summary(r)}; {r['simulated_s']:.1f} s simulated in {r['wall_s']:.1f} s "
        f"({r['real_time_factor']}x real time)"
    )
    if args.report:
        from .io import write_text_atomic

        write_text_atomic(args.report, dumps_json(r, indent=1) + "\n")
        print(f"wrote {args.report}")
    if args.video:
        print(f"wrote {args.video}")
    return 0 if r["success"] else 1


def _print_plan(r) -> None:
    if r.success:
        c = r.costs
        print(
            f"{r.algorithm}: success; total cost {c['total']:.3f} = transport {c['transport']:.3f} + "
            f"alpha {r.alpha:g} x reconfiguration {c['reconfiguration_m']:.3f} m; "
            f"{r.iterations} CHOMP iterations; "
            f"{len(r.segments)} segments, every one checked ({r.segments[-1].times[-1]:.1f} s of motion)"
        )
    else:
        print(f"{r.algorithm}: {r.status} at stage {r.stage}: {r.reason}")
    _print_arms(r.info.get("grasping_arms", []))


def _print_arms(tried) -> None:
    """The arms considered for the grasp (tasks.task_for), where another than the scene's was."""
    for a in tried:
        how = "certified" if a["certified"] else "a search"
        print(f"  {a['arm']} grasps" if a["chosen"] else f"  {a['arm']} refused ({how}): {a['reason']}")


def _cmd_bench_book(args) -> int:
    from .experiments.book_bench import run_benchmark, scene_list

    _check_seed_planner(args.seed_planner)
    check_output(args.out, "--out", directory=True)
    stats = run_benchmark(
        args.out,
        jobs=args.jobs,
        resume=args.resume,
        scenes=scene_list(args.scenes),
        seeds=args.seeds,
        **({} if args.alphas is None else {"alphas": args.alphas}),
        seed_planner=args.seed_planner,
        executor=args.executor,
        address=args.address,
        cache=False if args.no_cache else args.cache,
        budget=args.budget,
        ompl_log=args.ompl_log,
        trust_cache=args.trust_cache,
    )
    t = Table(title="book benchmark (H1)")
    t.add_column("algorithm")
    t.add_column("success")
    t.add_column("median single-run s")
    for a, v in stats["success"].items():
        t.add_row(a, f"{v:.1%}", f"{stats['single_run_s'][a]:.3f}")
    console.print(t)
    print(f"H1: {stats['h1_verdict']}; H2: {stats['h2_verdict']}")
    print(f"report: {Path(args.out) / 'report.md'}")
    summary = {
        "cases": stats["cases"],
        "success": stats["success"],
        "pregrasp_success_where_s_reachable": stats.get("pregrasp_success_where_s_reachable"),
        "h1": stats["pairs"],
        "h1_verdict": stats["h1_verdict"],
        "h2_verdict": stats["h2_verdict"],
        "bench_book_s": round(stats["wall_s"], 1),
        "executor": stats["executor"],
        "cache": stats["cache"],
    }
    print(dumps_json(summary))
    return 0


def _cmd_bench_ompl_log(args) -> int:
    from .experiments.ompl_log import convert_jsonl

    src = Path(args.results)
    if not src.is_file():
        raise PregraspInputError(src, "<file>", "does not exist", "a results.jsonl of pregrasp bench book")
    check_output(args.out, "--out", directory=True)
    paths = convert_jsonl(src, args.out)
    if not paths:
        raise PregraspInputError(src, "<file>", "holds no finished cases", "a results.jsonl with cases")
    for p in paths:
        print(f"wrote {p}")
    print(f"load them with: ompl_benchmark_statistics {' '.join(str(p) for p in paths)} -d benchmark.db")
    return 0


def _cmd_bench_diff(args) -> int:
    """Exit 0 when both files hold the same cases with identical rows (timings, workers and cache
    events aside), 1 otherwise, naming the cases that differ."""
    from .experiments.book_bench import case_key, comparable, read_done

    rows = []
    for f in (args.a, args.b):
        if not Path(f).is_file():
            raise PregraspInputError(f, "<file>", "does not exist", "a results.jsonl of pregrasp bench book")
        rows.append({case_key(r): comparable(r) for r in read_done(Path(f), repair=False)})
    a, b = rows
    only = sorted(set(a) ^ set(b), key=str)
    differ = sorted((k for k in set(a) & set(b) if a[k] != b[k]), key=str)
    print(f"{len(set(a) & set(b))} cases in both; {len(differ)} differ; {len(only)} in one file only")
    for k in differ[:20]:
        fields = sorted(
            f"{alg}.{f}"
            for alg in a[k]["algorithms"]
            for f in a[k]["algorithms"][alg]
            if a[k]["algorithms"][alg][f] != b[k]["algorithms"].get(alg, {}).get(f)
        )
        print(f"  differs: {k}: {', '.join(fields) or 'case fields'}")
    for k in only[:20]:
        print(f"  in {'the first' if k in a else 'the second'} only: {k}")
    return 0 if not differ and not only else 1


def _cmd_bench_drill(args) -> int:
    from .experiments.drill_bench import run_drill_bench

    check_output(args.out, "--out", directory=True)
    stats = run_drill_bench(args.out, n_starts=args.starts, seed=args.seed, scene=args.scene)
    c, t = stats["counts"], stats["timing"]
    print(
        f"{c['infeasible_without']} of {c['starts']} lifts exceed a motor's continuous torque without "
        f"reconfiguration; after it, {c['fixed_ours']} of them are feasible with our u_f, "
        f"{c['fixed_paper']} with the paper's (17)"
    )
    print(
        f"CHOMP per iteration: {t['iter_ms_plain']:.3f} ms plain, {t['iter_ms_constrained']:.3f} ms with the "
        f"constraint and start costs (x{t['ratio']:.2f}; the paper: 30 -> 38 ms, x1.27)"
    )
    print(f"report: {Path(args.out) / 'report.md'}")
    return 0


def _fmt(costs: dict, key: str) -> str:
    v = costs.get(key)
    return "-" if v is None or v != v else f"{v:.3f}"


def _cmd_demo(args) -> int:
    import time

    from . import algorithms
    from .pipeline import plan
    from .planners.files import write_plan
    from .scene.scene import load_scene
    from .tasks import task_for
    from .viz.plan import plan_figure
    from .viz.topview import scene_figure

    t0 = time.perf_counter()
    s = load_scene(args.scene)
    out = check_output(args.out, "--out", directory=True)
    console.print(f"[bold]pregrasp demo[/bold]: scene {s.name} ({s.description})")
    print(f"figure: {scene_figure(s, out / f'{s.name}_scene.png')}")
    task = task_for(s)
    t = Table(title=f"{s.name}: the three planners, alpha = {args.alpha:g}")
    for col in ("algorithm", "status", "total cost", "transport", "push (m)", "time (s)"):
        t.add_column(col)
    bests = {}
    for alg in algorithms.PAPER:
        best = None
        for seed in range(args.seeds):
            r = plan(task, algorithm=alg, alpha=args.alpha, seed=seed)
            if best is None or (r.success and (not best.success or r.costs["total"] < best.costs["total"])):
                best = r
            if algorithms.get(alg).one_start:  # e.g. Pre-Grasp CHOMP: its start is the optimum
                break
        r = bests[alg] = best
        write_plan(r, out / f"{s.name}_{alg}.json", scene=s)
        plan_figure(task, r, out / f"{s.name}_{alg}.png")
        c = r.costs
        t.add_row(
            alg,
            "success" if r.success else f"failed: {r.stage}",
            _fmt(c, "total"),
            _fmt(c, "transport"),
            _fmt(c, "reconfiguration_m"),
            f"{r.timings.get('total_s', sum(r.timings.values())):.2f}",
        )
        if not r.success:
            print(f"  {alg}: {r.reason}")
    console.print(t)
    if not args.no_video:  # the Reconfiguration CHOMP plan, run in physics
        from .sim.run import simulate, video_environment

        video_environment()
        plan_file, video = out / f"{s.name}_reconfiguration.json", out / f"{s.name}_reconfiguration.mp4"
        if bests["reconfiguration"].success:  # the grasp as it is (its fingers), then the motion with a weld
            print(f"{_physics_summary(simulate(plan_file))}")
            print(f"{_physics_summary(simulate(plan_file, video=video, weld=True))}; video: {video}")
    print(f"plans and figures in {out}/ ({time.perf_counter() - t0:.1f} s)")
    return 0


def _whole(minimum: int):
    """argparse type: a whole number >= ``minimum``."""

    def parse(text: str) -> int:
        try:
            n = int(text)
        except ValueError:
            n = minimum - 1
        if n < minimum:
            raise argparse.ArgumentTypeError(f"is {text!r}; expected a whole number >= {minimum}")
        return n

    return parse


_count = _whole(1)  # how many: cases, scenes, jobs, starts
_index = _whole(0)  # which: a seed


def _finite(text: str) -> float:
    """argparse type: a finite number."""
    try:
        v = float(text)
    except ValueError:
        v = float("nan")
    if v != v or v in (float("inf"), float("-inf")):
        raise argparse.ArgumentTypeError(f"is {text!r}; expected a finite number")
    return v


def _weight(text: str) -> float:
    """argparse type: a finite number >= 0 (the reconfiguration weight alpha)."""
    v = _finite(text)
    if v < 0:
        raise argparse.ArgumentTypeError(f"is {text!r}; expected a finite number >= 0")
    return v


def _weights(text: str) -> tuple[float, ...]:
    """argparse type: a comma-separated list of alphas (each a finite number >= 0); empty: none."""
    try:
        return tuple(_weight(t) for t in text.split(",") if t.strip())
    except argparse.ArgumentTypeError:
        raise argparse.ArgumentTypeError(
            f"is {text!r}; expected comma-separated finite numbers >= 0, e.g. 0.1,1,10"
        ) from None


class _Parser(argparse.ArgumentParser):
    """argparse that refuses in one line (no usage block), exit status 2; a command given without
    its subcommand prints its usage and the list of subcommands instead (to stderr, exit 2)."""

    def error(self, message: str):
        commands = [a for a in self._actions if isinstance(a, argparse._SubParsersAction)]
        if any(a.dest in message.split(": ", 1)[-1].split(", ") for a in commands if a.required):
            self.print_help(sys.stderr)
            self.exit(2, f"{self.prog}: error: a command is required: one of the above\n")
        self.exit(2, f"{self.prog}: error: {message}\n")


def check_output(path: str, option: str, directory: bool = False) -> Path:
    """Refuse an output path that cannot be written, before any work, naming the user's path and
    option; nothing is created (the nearest existing directory is probed with a temporary file)."""
    import tempfile

    p = Path(path)
    expected = "a directory that can be created" if directory else "a file path in a writable directory"
    if not str(path).strip():
        raise PregraspInputError(repr(path), option, "is empty", expected)
    if not directory and (p.is_dir() or str(path).endswith("/")):
        raise PregraspInputError(path, option, "is a directory", "a file path")
    if directory and p.exists() and not p.is_dir():
        raise PregraspInputError(path, option, "is a file", "a directory")
    base = p if directory else p.parent
    while not base.exists():
        base = base.parent
    if not base.is_dir():
        raise PregraspInputError(path, option, f"lies under {base}, which is not a directory", expected)
    try:
        with tempfile.TemporaryFile(dir=base):
            pass
    except OSError as e:
        raise PregraspInputError(path, option, f"cannot be written ({e.strerror or e})", expected) from None
    return p


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="pregrasp", description="Pregrasp manipulation as trajectory optimization.")
    sub = p.add_subparsers(dest="command", required=True)

    _scenes_commands(sub)
    _planning_commands(sub)
    _bench_commands(sub)
    _demo_command(sub)
    return p


def _scenes_commands(sub) -> None:
    """The parsers of scenes: list, show, generate."""
    sc = sub.add_parser("scenes", help="list or inspect scenes").add_subparsers(
        dest="scenes_cmd", required=True
    )
    sc.add_parser("list", help="one shipped scene a line, name first").set_defaults(func=_cmd_scenes_list)
    show = sc.add_parser("show", help="validate a scene and draw its top view")
    show.add_argument("scene", help="a shipped scene's name or a path to a scene YAML file")
    show.add_argument("--figure", help="write the top view to this PNG file")
    show.add_argument(
        "--reach",
        help="write S (by arm and grasp) over the push-reachable region to this PNG file, every edge "
        "pose left out of S marked with what refused it, and say whether the scene is infeasible",
    )
    show.set_defaults(func=_cmd_scenes_show)
    gen = sc.add_parser(
        "generate", help="write random book scenes (every valid one; the infeasible ones reported as such)"
    )
    gen.add_argument(
        "--no-claims", action="store_true", help="do not build each scene's task to report its claim"
    )
    gen.add_argument("--count", type=_count, required=True, help="how many scenes")
    gen.add_argument("--seed", type=_index, default=0, help="the same seed writes the same scenes")
    gen.add_argument("--out", required=True, help="directory for the scene files (gen_<seed>_<k>.yaml)")
    gen.add_argument("--settings", help="generator settings YAML (default: the shipped book_scenes.yaml)")
    gen.set_defaults(func=_cmd_scenes_generate)


def _planning_commands(sub) -> None:
    """The parsers of push, plan, simulate, view."""
    push = sub.add_parser("push", help="plan a push from the object's start to a table pose")
    push.add_argument("scene", help="a shipped scene's name or a path to a scene YAML file")
    push.add_argument(
        "--to",
        nargs=3,
        type=_finite,
        required=True,
        metavar=("X", "Y", "THETA"),
        help="target pose in the table frame (m, m, rad)",
    )
    push.add_argument("--figure", help="draw the cost field and the path to this PNG file")
    push.add_argument("--follow", action="store_true", help="also solve the pushing arm's trajectory")
    push.add_argument(
        "--no-arm", action="store_true", help="ignore the arm's reach when building the lattice"
    )
    push.set_defaults(func=_cmd_push)

    from . import algorithms

    pl = sub.add_parser(
        "plan", help="plan a scene's task (book or drill) with one algorithm and write the plan"
    )
    pl.add_argument("scene")
    pl.add_argument(
        "--algorithm",
        default="reconfiguration",
        choices=algorithms.names(),
        help="which the scene's task offers is a task fact (data/tasks/<type>.yaml)",
    )
    pl.add_argument(
        "--alpha", type=_weight, default=1.0, help="weight of the reconfiguration cost (per metre)"
    )
    pl.add_argument("--seed", type=_index, default=0, help="which sampled start seeds the trajectory")
    pl.add_argument(
        "--seed-planner",
        default="auto",
        help="the transport's seed: straight (the paper's line), rrtconnect or any OMPL geometric "
        "planner by name (RRTstar, PRM, BITstar, ...), or auto (default: straight, then RRTConnect "
        "if CHOMP ends in collision)",
    )
    pl.add_argument("--out", required=True, help="plan JSON file (CSV trajectories are written next to it)")
    pl.add_argument("--figure", help="draw the plan to this PNG file")
    pl.add_argument("--video", help="run the plan in physics (MuJoCo) and write an MP4 of it")
    pl.set_defaults(func=_cmd_plan)

    sm = sub.add_parser(
        "simulate", help="run a plan file in physics (MuJoCo) and report where the object ends"
    )
    sm.add_argument("plan", help="a plan JSON written by pregrasp plan (status success)")
    sm.add_argument("--video", help="write an MP4 of the whole run (offscreen, headless)")
    sm.add_argument("--report", help="write the report (per segment and final) as JSON")
    sm.add_argument(
        "--open-loop",
        action="store_true",
        help="execute the pushes exactly as planned (default: re-plan the rest of the push from the "
        "observed book after each push run)",
    )
    sm.add_argument(
        "--weld",
        action="store_true",
        help="weld the object to the hand while it is held (default: a hand that closes holds it by "
        "its fingers' friction; a fixed gripper by its contacts)",
    )
    sm.set_defaults(func=_cmd_simulate)

    ex = sub.add_parser("export", help="write a plan for other tools: a ROS 2 bag (rosbag2, MCAP)")
    ex.add_argument("plan", help="a plan JSON written by pregrasp plan (status success, schema 6)")
    ex.add_argument(
        "--ros2-bag",
        required=True,
        metavar="DIR",
        help="the rosbag2 directory to write (it must not exist): one JointTrajectory per segment, "
        "the scene as a MarkerArray, the object's pose on /tf",
    )
    ex.set_defaults(func=_cmd_export)

    vw = sub.add_parser("view", help="view a plan in the browser (viser, localhost): robot, scene, timeline")
    vw.add_argument("plan", help="a plan JSON written by pregrasp plan")
    vw.add_argument("--host", default="127.0.0.1")
    vw.add_argument("--port", type=int, default=8080)
    vw.set_defaults(func=_cmd_view)


def _bench_commands(sub) -> None:
    """The parsers of bench: book, ompl-log, diff, drill."""
    bench = sub.add_parser("bench", help="run a benchmark").add_subparsers(dest="bench_cmd", required=True)
    bb = bench.add_parser("book", help="the book-to-shelf benchmark (H1 and H2)")
    bb.add_argument("--out", required=True)
    bb.add_argument("--jobs", type=_count, default=2)
    bb.add_argument("--resume", action="store_true", help="keep finished cases and run the rest")
    bb.add_argument(
        "--scenes",
        help="a directory of scene files (e.g. from `scenes generate`) or a comma-separated list of "
        "scene names and paths (default: the shipped book scenes)",
    )
    bb.add_argument("--seeds", type=_count, default=14, help="cases per scene (the paper: 14)")
    bb.add_argument(
        "--alphas",
        type=_weights,
        help="the H2 sweep's alphas, comma-separated (default: 8 on a log grid from 0.1 to 31.6; "
        "an empty string: no H2 cases)",
    )
    bb.add_argument(
        "--seed-planner",
        default="straight",
        help="transport seeds (as for plan); the paper's protocol is straight lines (default)",
    )
    bb.add_argument(
        "--executor",
        choices=("local", "ray"),
        default="local",
        help="local: a process pool of --jobs workers (default); ray: one Ray task per case "
        "(pip install 'pregrasp[cluster]')",
    )
    bb.add_argument(
        "--address",
        help="with --executor ray: an existing Ray cluster (e.g. ray://head:10001 or auto); default: "
        "a local Ray of --jobs CPUs started for the run",
    )
    bb.add_argument(
        "--cache",
        help="directory of the scenes' cached push lattices and cost fields (default: "
        "$PREGRASP_CACHE or ~/.cache/pregrasp)",
    )
    bb.add_argument("--no-cache", action="store_true", help="build every lattice in every worker")
    bb.add_argument(
        "--trust-cache",
        action="store_true",
        help="use a cache directory that other users can write to (refused otherwise; its entries "
        "are still verified, and every plan is still checked exactly)",
    )
    bb.add_argument(
        "--budget",
        choices=("time", "iterations"),
        default="time",
        help="the equal budget of the restarts: time (the paper's; depends on the machine) or "
        "iterations (equal CHOMP iterations: the same rows on any machine or executor)",
    )
    bb.add_argument(
        "--ompl-log",
        help="also write the results in OMPL's benchmark log format into this directory (one log "
        "per scene; `ompl_benchmark_statistics` and Planner Arena read them)",
    )
    bb.set_defaults(func=_cmd_bench_book)
    bo = bench.add_parser(
        "ompl-log", help="convert a book benchmark's results.jsonl to OMPL's benchmark log format"
    )
    bo.add_argument("results", help="a results.jsonl written by `pregrasp bench book`")
    bo.add_argument("--out", required=True, help="directory for the logs (one <scene>.log per scene)")
    bo.set_defaults(func=_cmd_bench_ompl_log)
    bdf = bench.add_parser(
        "diff", help="compare two book benchmark results.jsonl case by case, timings and workers aside"
    )
    bdf.add_argument("a", help="a results.jsonl")
    bdf.add_argument("b", help="another results.jsonl (e.g. the same sweep by another executor)")
    bdf.set_defaults(func=_cmd_bench_diff)
    bd = bench.add_parser("drill", help="the drill lift with torque-aware reconfiguration")
    bd.add_argument("--out", required=True)
    bd.add_argument("--starts", type=_count, default=20, help="random start poses")
    bd.add_argument("--seed", type=_index, default=0)
    bd.add_argument("--scene", default="drill_01", help="a drill scene: shipped name or YAML path")
    bd.set_defaults(func=_cmd_bench_drill)


def _demo_command(sub) -> None:
    """The parsers of demo."""
    demo = sub.add_parser("demo", help="run the main job on the default scene")
    demo.add_argument("--scene", default="book_01")
    demo.add_argument("--out", default="demo_out")
    demo.add_argument("--alpha", type=_weight, default=1.0)
    demo.add_argument(
        "--seeds",
        type=_count,
        default=4,
        help="sampled starts tried per algorithm (the cheapest success is shown)",
    )
    demo.add_argument("--no-video", action="store_true", help="skip the physics run and its video")
    demo.set_defaults(func=_cmd_demo)


# Third-party modules whose import swallows a KeyboardInterrupt (trimesh, imported by yourdfpy,
# wraps any exception of its optional imports, the interrupt included, and then fails with a
# TypeError): imported while a Ctrl-C is only recorded, and the interrupt raised once they are in.
_GUARDED_IMPORTS = ("yourdfpy", "coal")


def _import_guarded() -> None:
    import importlib
    import signal

    hit: list = []
    previous = signal.signal(signal.SIGINT, lambda *_: hit.append(True))
    try:
        for name in _GUARDED_IMPORTS:
            importlib.import_module(name)
    finally:
        signal.signal(signal.SIGINT, previous)
    if hit:
        note_sigint()
        raise KeyboardInterrupt


def main(argv: list[str] | None = None) -> int:
    import signal
    import threading

    clear_sigint()
    previous = None
    if threading.current_thread() is threading.main_thread():
        previous = signal.signal(signal.SIGINT, on_sigint)  # records a Ctrl-C a callback swallows
    hook = sys.unraisablehook

    def unraisable(u):  # a recorded Ctrl-C that a __del__ or a C callback swallowed: no traceback
        if not (isinstance(u.exc_value, KeyboardInterrupt) and sigint_seen()):
            hook(u)

    sys.unraisablehook = unraisable
    try:
        # the parser imports the algorithms (numpy and more): a Ctrl-C there is the command's too
        args = build_parser().parse_args(argv)
        _import_guarded()
        check_interrupt()  # one an import swallowed: before any work starts
        code = args.func(args)
        check_interrupt()  # one swallowed on the way: the command was interrupted all the same
        return code
    except PregraspInputError as e:
        print(f"pregrasp: error: {e}", file=sys.stderr)
        return 2
    except BenchmarkInterrupted as e:
        print(f"pregrasp: {e}", file=sys.stderr)
        return 130
    except KeyboardInterrupt:
        print("pregrasp: interrupted; nothing half-written was kept", file=sys.stderr)
        return 130
    except BenchmarkError as e:
        first, _, rest = str(e).partition("\n")
        print(f"pregrasp: error: a benchmark case failed: {first}", file=sys.stderr)
        if rest:
            print(rest, file=sys.stderr, end="")
        return 1
    except BrokenPipeError:  # the reader of the output went away (`pregrasp scenes list | head`)
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())  # no second error at exit
        return 0
    except OSError as e:  # an input path that cannot be used: say which, no traceback
        where = f" {e.filename}:" if e.filename else ""
        if e.errno in FULL:
            print(
                f"pregrasp: error:{where} the disk is full ({e.strerror}); every file written before "
                "is intact (a benchmark keeps its complete rows: --resume continues it)",
                file=sys.stderr,
            )
            return 1
        print(
            f"pregrasp: error:{where} {e.strerror or e}; expected a path that can be read or written",
            file=sys.stderr,
        )
        return 2
    finally:
        sys.unraisablehook = hook
        if previous is not None:
            signal.signal(signal.SIGINT, previous)


def run() -> None:
    """The ``pregrasp`` command (and ``python -m pregrasp``): :func:`main`, exiting with its code.
    An interrupted command exits 130 at once: a Ctrl-C that escaped code the interpreter ran
    through its C API (one of the swallowed ones, :mod:`pregrasp.errors`) leaves a flag that makes
    ``python -m`` end by SIGINT (status -2, not 130) however it was handled; everything is written
    or cleaned up by then, only the streams are flushed."""
    code = main()
    if code == 130:
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(130)
    sys.exit(code)


if __name__ == "__main__":
    run()
