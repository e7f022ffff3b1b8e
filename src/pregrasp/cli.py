"""The ``pregrasp`` command line. Bad input prints one message and exits 2, without a traceback."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from rich.console import Console
from rich.table import Table

from .errors import PregraspInputError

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
    return 0


def _cmd_push(args) -> int:
    import numpy as np

    from .push.planner import PushPlanner
    from .scene.scene import load_scene
    from .viz.push import push_figure

    s = load_scene(args.scene)
    planner = PushPlanner(s, arm_aware=not args.no_arm)
    target = np.array(args.to, float)
    r = planner.plan(target, chain=s.chain() if args.follow else None, q_seed=s.start_q)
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


def _cmd_demo(args) -> int:
    from .scene.scene import load_scene
    from .viz.topview import scene_figure

    out = Path(args.out)
    s = load_scene(args.scene)
    console.print(f"[bold]pregrasp demo[/bold]: scene {s.name} ({s.description})")
    path = scene_figure(s, out / f"{s.name}_scene.png")
    print(f"figure: {path}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="pregrasp", description="Pregrasp manipulation as trajectory optimization."
    )
    sub = p.add_subparsers(dest="command", required=True)

    sc = sub.add_parser("scenes", help="list or inspect scenes").add_subparsers(
        dest="scenes_cmd", required=True
    )
    sc.add_parser("list", help="one shipped scene a line, name first").set_defaults(func=_cmd_scenes_list)
    show = sc.add_parser("show", help="validate a scene and draw its top view")
    show.add_argument("scene", help="a shipped scene's name or a path to a scene YAML file")
    show.add_argument("--figure", help="write the top view to this PNG file")
    show.set_defaults(func=_cmd_scenes_show)

    push = sub.add_parser("push", help="plan a push from the object's start to a table pose")
    push.add_argument("scene", help="a shipped scene's name or a path to a scene YAML file")
    push.add_argument(
        "--to",
        nargs=3,
        type=float,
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

    demo = sub.add_parser("demo", help="run the main job on the default scene")
    demo.add_argument("--scene", default="book_01")
    demo.add_argument("--out", default="demo_out")
    demo.set_defaults(func=_cmd_demo)
    return p


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except PregraspInputError as e:
        print(f"pregrasp: error: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
