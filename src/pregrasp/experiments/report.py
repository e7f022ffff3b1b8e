"""report.md and the figures of the book benchmark (the paper's Fig. 4-8, with our numbers)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..algorithms import PAPER
from ..io import write_text_atomic
from ..viz.figures import new_figure, save_figure

NAMES = {
    "reconfiguration": "Reconfiguration CHOMP",
    "pregrasp": "Pre-Grasp CHOMP",
    "startset": "Start-Set CHOMP",
}
COLORS = {"reconfiguration": "#2ca02c", "pregrasp": "#1f77b4", "startset": "#ff7f0e"}


def write_report(
    out: Path, rows: list[dict], stats: dict, figures: bool = True, sources: dict | None = None
) -> Path:
    """report.md and figures; ``sources`` maps a row's scene id to what loads it (a scene file's
    path for scenes that are not shipped; shipped names load by themselves)."""
    figs = []
    if figures:
        figs = _figures(out, rows, stats, sources or {})
    lines = ["# Book-to-shelf benchmark", ""]
    lines += [
        f"Cases: {stats['cases']} (scenes x seeds), 3 algorithms, equal time per case. "
        "All plans verified: push path exists, arm follows it, exact transport check (coal).",
        "",
    ]
    lines += _h1_lines(stats) + _paper_lines(stats) + _failure_lines(rows, stats) + _h2_lines(stats)
    if "wall_s" in stats:
        lines += [
            f"This invocation ran {stats.get('ran_now', '?')} jobs in {stats['wall_s']:.0f} s "
            "(report and figures not included); a resumed run only counts the jobs it ran.",
            "",
        ]
    if figs:
        lines += ["## Figures", ""] + [f"![{p.stem}]({p.name})" for p in figs] + [""]
    path = out / "report.md"
    write_text_atomic(path, "\n".join(lines))
    return path


def _h1_lines(stats: dict) -> list[str]:
    """H1's tables: success and single-run time, the paired comparisons, the verdict."""
    lines: list[str] = []
    lines += [
        "## H1: success, cost, time",
        "",
        "| algorithm | success rate | median single-run time (s) |",
        "|---|---|---|",
    ]
    for a in PAPER:
        lines.append(f"| {NAMES[a]} | {stats['success'][a]:.1%} | {stats['single_run_s'][a]:.3f} |")
    lines += [
        "",
        "Paired comparisons (Reconfiguration CHOMP vs. the other), cost on cases where both succeed:",
        "",
        "| vs | n both | mean total cost R / other | t | dof | p | mean time R / other (s) | t | dof | p |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for o, p in stats["pairs"].items():
        cost = (
            (
                f"{p['cost_reconfiguration']:.3f} / {p['cost_other']:.3f} | {p['cost_t']:.2f} | "
                f"{p['cost_dof']} | "
                f"{p['cost_p']:.3g}"
            )
            if "cost_t" in p
            else "- | - | - | -"
        )
        tm = (
            (
                f"{p['time_reconfiguration']:.3f} / {p['time_other']:.3f} | {p['time_t']:.2f} | "
                f"{p['time_dof']} | "
                f"{p['time_p']:.3g}"
            )
            if "time_t" in p
            else "- | - | - | -"
        )
        lines.append(f"| {NAMES[o]} | {p['n_both']} | {cost} | {tm} |")
    lines += [
        "",
        f"**H1 verdict: {stats['h1_verdict']}.** (H1: Reconfiguration CHOMP has a greater success rate "
        "and lower total cost than planners that ignore or fix the reconfiguration.)",
        "",
    ]
    return lines


def _paper_lines(stats: dict) -> list[str]:
    """Beside the paper (its Sec. VI-A; Fig. 6 itself is not recoverable: docs/design.md §3), and
    Pre-Grasp CHOMP where S is push-reachable."""
    lines: list[str] = []
    vp = stats.get("vs_paper", {}).get("startset", {})
    ps = stats["pairs"].get("startset", {})

    def pct(v):
        return "-" if v is None else f"{v:+.0%}"

    lines += [
        "### Beside the paper (Reconfiguration CHOMP vs Start-Set CHOMP)",
        "",
        "| measure | paper | ours |",
        "|---|---|---|",
        f"| success, R minus Start-Set | +29 % | {pct(vp.get('success_difference'))} |",
        f"| total cost where both succeed, R lower by | 12 % | {pct(vp.get('cost_lower_fraction'))} |",
        "| cases where both succeed | 51 (from t(50)) | " + f"{ps.get('n_both', 0)} |",
        "| paired t of cost (dof) | 16.58 (50) | "
        + (f"{ps['cost_t']:.2f} ({ps['cost_dof']})" if "cost_t" in ps else "-")
        + " |",
        "| paired t of single-run time (dof); R slower | 36.03 (50) | "
        + (f"{ps['time_t']:.2f} ({ps['time_dof']})" if "time_t" in ps else "-")
        + " |",
        "",
    ]
    pr = stats.get("pregrasp_success_where_s_reachable")
    if pr is not None:
        lines += [
            f"Pre-Grasp CHOMP on the {stats['s_reachable_cases']} cases whose start set has a pose a push "
            f"reaches (its argmin of u_R* exists): {pr:.1%} success.",
            "",
        ]
    return lines


def _failure_lines(rows: list[dict], stats: dict) -> list[str]:
    """Where plans failed (stages, push targets), the certified infeasible cases, success per scene."""
    lines: list[str] = []
    # failure breakdown
    stage_names = ("push_lattice", "grasp", "transport", "validation", "arm_follow")
    lines += [
        "Where plans failed (stage of the best attempt); for `push_lattice`, why no push reaches the "
        "optimizer's pose (occupied: an obstacle within the clearance of the book there; unstable: "
        "off the table's stable region; no_hand_contact: the hand cannot touch any side there; "
        "unreachable: a free pose the push graph does not reach):",
        "",
        "| algorithm | " + " | ".join(stage_names) + " | push targets |",
        "|---" * 7 + "|",
    ]
    h1 = [r for r in rows if r["kind"] == "h1"]
    for a in PAPER:
        fl = stats.get("failures", {}).get(a, {"stages": {}, "push_targets": {}})
        tg = ", ".join(f"{k} {v}" for k, v in sorted(fl["push_targets"].items())) or "-"
        lines.append(
            f"| {NAMES[a]} | " + " | ".join(str(fl["stages"].get(s, 0)) for s in stage_names) + f" | {tg} |"
        )
    inf = stats.get("infeasible", {})
    lines += [
        "",
        "Of those, certified infeasible (no plan exists in the model: S empty by the model's own "
        "refusals, or no push reaches S, at S's step and the lattice's resolution; the evidence is "
        "the plan's): "
        + ", ".join(f"{NAMES[a]} {inf.get(a, 0)}" for a in PAPER)
        + f"; cases infeasible for all three: {stats.get('infeasible_cases', 0)}.",
    ]
    lines += ["", "Per scene success (reconfiguration / pre-grasp / start-set):", ""]
    for scene in sorted({r["scene"] for r in h1}):
        rs = [r for r in h1 if r["scene"] == scene]
        lines.append(
            f"- {scene}: "
            + " / ".join(f"{np.mean([r['algorithms'][a]['success'] for r in rs]):.0%}" for a in PAPER)
        )
    return lines


def _h2_lines(stats: dict) -> list[str]:
    """H2: the alpha trade-off's table and verdict."""
    lines: list[str] = []
    lines += [
        "",
        "## H2: the alpha trade-off",
        "",
        "Cases seeded at the optimal reconfiguration pose; Start-Set seeded there too "
        "(reconfiguration-informed).",
        "",
        "| alpha | R success | best-other success | R cost | best of Pre-Grasp/Start-Set cost "
        "| Pre-Grasp | Start-Set | "
        "R time (s) | best-other time (s) |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for a, h in stats["h2"].items():
        lines.append(
            f"| {a:.3g} | {h['reconfiguration_success']:.0%} | {h['best_other_success']:.0%} | "
            f"{f(h['reconfiguration_cost'])} | {f(h['best_other_cost'])} | {f(h['pregrasp_cost'])} | "
            f"{f(h['startset_cost'])} | {h['reconfiguration_time_s']:.3f} | {h['best_other_time_s']:.3f} |"
        )
    frac = stats.get("h2_reconfiguration_no_worse_fraction")
    lines += [
        "",
        f"**H2 verdict: {stats['h2_verdict']}** (Reconfiguration CHOMP's cost no worse than the best of "
        f"the other two in {'-' if frac is None else f'{frac:.0%}'} of the (alpha, scene) pairs where both "
        "succeed; the best of the two costs their summed time).",
        "",
    ]
    return lines


def f(v) -> str:
    return "-" if v is None else f"{v:.3f}"


def _figures(out: Path, rows: list[dict], stats: dict, sources: dict) -> list[Path]:
    from ..push.planner import PushPlanner
    from ..scene.scene import load_scene as _load

    def load_scene(name):
        return _load(sources.get(name, name))

    from ..viz.push import push_figure
    from ..viz.topview import draw_scene

    figs = []
    scenes = sorted({r["scene"] for r in rows})
    # Fig. 4: the scenes
    n = len(scenes)
    cols = 3
    fig, axes = new_figure(int(np.ceil(n / cols)), cols, figsize=(12, 4 * int(np.ceil(n / cols))))
    for ax, name in zip(np.ravel(axes), scenes, strict=False):
        s = load_scene(name)
        draw_scene(ax, s)
        ax.autoscale()
        ax.set_title(name, fontsize=9)
    for ax in np.ravel(axes)[n:]:
        ax.axis("off")
    figs.append(_save(fig, out / "fig4_scenes.png"))
    # Fig. 5: one scene's cost field and a push path to the best reconfiguration plan's o_tau
    h1 = [r for r in rows if r["kind"] == "h1"]
    pick = next((r for r in h1 if r["algorithms"]["reconfiguration"]["success"]), h1[0] if h1 else None)
    if pick is not None:
        s = load_scene(pick["scene"])
        P = PushPlanner(s)
        f, _, _ = P.cost_field()
        o = pick["algorithms"]["reconfiguration"]["object_pose"]
        path = f.path_to(o, s) if o is not None else None
        figs.append(
            push_figure(
                s,
                f,
                path,
                out / "fig5_push_path.png",
                target=o,
                title=f"{s.name}: u_R* and the push path to Reconfiguration CHOMP's o_tau",
            )
        )
    # Fig. 6: success, cost, time
    fig, axes = new_figure(1, 3, figsize=(13, 4))
    axes[0].bar(
        [NAMES[a] for a in PAPER],
        [stats["success"][a] for a in PAPER],
        color=[COLORS[a] for a in PAPER],
    )
    axes[0].set_ylabel("success rate")
    for i, o in enumerate(("pregrasp", "startset")):
        p = stats["pairs"][o]
        if "cost_reconfiguration" in p:
            axes[1].bar(
                [2 * i, 2 * i + 0.8],
                [p["cost_reconfiguration"], p["cost_other"]],
                color=[COLORS["reconfiguration"], COLORS[o]],
                width=0.7,
            )
    axes[1].set_xticks([0.4, 2.4], ["R vs Pre-Grasp", "R vs Start-Set"])
    axes[1].set_ylabel("mean total cost (both succeed)")
    axes[2].bar(
        [NAMES[a] for a in PAPER],
        [stats["single_run_s"][a] for a in PAPER],
        color=[COLORS[a] for a in PAPER],
    )
    axes[2].set_ylabel("median single-run time (s)")
    for ax in axes:
        ax.tick_params(axis="x", labelsize=7)
    figs.append(_save(fig, out / "fig6_success_cost_time.png"))
    # Fig. 7: one scene's three plans at low and high alpha (o_tau of each, drawn on the scene)
    h2 = [r for r in rows if r["kind"] == "h2"]
    if h2:
        name = pick["scene"] if pick is not None else h2[0]["scene"]
        al = sorted({r["alpha"] for r in h2 if r["scene"] == name})
        if al:
            s = load_scene(name)
            fig, axes = new_figure(1, 2, figsize=(12, 5.5))
            for ax, a in zip(axes, (al[0], al[-1]), strict=True):
                draw_scene(ax, s)
                r = next(r for r in h2 if r["scene"] == name and r["alpha"] == a)
                for alg in PAPER:
                    o = r["algorithms"][alg]["object_pose"]
                    if o is None:
                        continue
                    T = s.T_world_object(o)
                    c, sn = T[0, 0], T[1, 0]
                    ok = r["algorithms"][alg]["success"]
                    ax.arrow(
                        T[0, 3],
                        T[1, 3],
                        0.08 * c,
                        0.08 * sn,
                        width=0.008,
                        color=COLORS[alg],
                        alpha=1 if ok else 0.4,
                        label=f"{NAMES[alg]} o_tau ({'ok' if ok else r['algorithms'][alg]['stage']})",
                    )
                ax.autoscale()
                ax.legend(fontsize=6, loc="upper left")
                ax.set_title(f"{name}, alpha = {a:.3g}", fontsize=9)
            figs.append(_save(fig, out / "fig7_plans_low_high_alpha.png"))
    # Fig. 8: the alpha sweep
    if stats["h2"]:
        a = np.array(sorted(stats["h2"]))
        fig, ax = new_figure(figsize=(6.5, 4.5))
        for key, label, col in (
            ("reconfiguration_cost", NAMES["reconfiguration"], COLORS["reconfiguration"]),
            ("pregrasp_cost", NAMES["pregrasp"], COLORS["pregrasp"]),
            ("startset_cost", NAMES["startset"], COLORS["startset"]),
            ("best_other_cost", "best of Pre-Grasp / Start-Set", "#7f7f7f"),
        ):
            v = [stats["h2"][x][key] for x in a]
            v = [np.nan if x is None else x for x in v]
            ax.plot(a, v, "o-", label=label, color=col)
        ax.set_xscale("log")
        ax.set_xlabel("alpha (weight of reconfiguration cost)")
        ax.set_ylabel("mean total cost")
        ax.legend(fontsize=7)
        figs.append(_save(fig, out / "fig8_alpha_sweep.png"))
    return figs


def _save(fig, path: Path) -> Path:
    return save_figure(fig, path, dpi=110)
