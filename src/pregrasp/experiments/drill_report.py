"""report.md of the drill experiment: tables from the numbers, and prose whose every conclusion
is decided by them (a comparison the numbers do not support is not stated)."""

from __future__ import annotations

from collections import Counter
from pathlib import Path

import numpy as np

from ..io import write_text_atomic
from .drill_bench import VARIANTS

NAMES = {
    "ours": "ours",
    "distance_only": "beta_f = 0 (u_d only)",
    "paper": "the paper's (17)",
    "ours_turn": "ours, turns priced",
    "distance_only_turn": "beta_f = 0, turns priced",
}


def _compare(a: int, b: int, what_a: str, what_b: str) -> str:
    """'A rescues more than B' style wording from two counts."""
    if a > b:
        return f"{what_a} rescues more than {what_b} ({a} against {b})"
    if a < b:
        return f"{what_a} rescues fewer than {what_b} ({a} against {b})"
    return f"{what_a} and {what_b} rescue as many ({a})"


def _worst_motor(rows, variant: str) -> tuple[int, int] | None:
    """The motor (1-based) most often the worst loaded among a variant's infeasible lifts, and how
    often; None if none is infeasible."""
    c = Counter(r[variant]["motor"] + 1 for r in rows if not r[variant]["feasible"])
    return c.most_common(1)[0] if c else None


def findings(stats: dict, rows: list) -> list[str]:
    """The conclusions the numbers support, as sentences."""
    c = stats["counts"]
    n_bad = c["infeasible_without"]
    out = []
    if n_bad == 0:
        return ["No start is over a motor's limit without reconfiguration: there is nothing to rescue here."]
    fo, fd = c["fixed_ours"], c["fixed_distance_only"]
    if fd >= 0.8 * fo:
        out.append(
            f"Freeing the start does most of the work: with beta_f = 0 (no torque term) reconfiguration "
            f"rescues {fd} of {n_bad} (ours: {fo}); the trajectory's smoothness moves the drill and "
            "the arm toward the lightly loaded goal posture by itself."
        )
    else:
        out.append(
            f"The torque term does the work: ours rescues {fo} of {n_bad}, beta_f = 0 (the free start "
            f"and u_d alone) {fd}."
        )
    per_mass = [{"mass": stats["mass"], **c}, *stats["heavier"]]
    parts = [
        _compare(h["fixed_ours_turn"], h["fixed_distance_only_turn"], "ours", "beta_f = 0")
        + f" of {h['infeasible_without']} ({h['mass']:g} kg)"
        for h in per_mass
    ]
    out.append(
        "Where turns are priced too (rho > 0), so that the smoothness cannot turn the drill for free: "
        + "; ".join(parts)
        + "."
    )
    fp, bp, bo = c["fixed_paper"], c["broken_paper"], c["broken_ours"]
    if fp < fo or bp > bo:
        wm = _worst_motor(rows, "paper")
        motor = f" (its most often saturated motor: {wm[0]}, in {wm[1]} lifts)" if wm else ""
        out.append(
            f"The paper's u_f (17), raw joint torques of the payload alone, does worse than ours: it "
            f"rescues {fp} (ours {fo}) and makes {bp} feasible lifts infeasible (ours {bo}){motor}; "
            "weighting each motor by its own continuous limit is what ours adds."
        )
    else:
        out.append(
            f"The paper's u_f (17) does as well as ours here: it rescues {fp} (ours {fo}), "
            f"breaks {bp} (ours {bo})."
        )
    if c["infeasible_posture"] > c["infeasible_as_grasped"]:
        out.append(
            f"Optimizing the grasp posture in the null space alone makes more lifts infeasible "
            f"({c['infeasible_posture']} against {c['infeasible_as_grasped']} as grasped): u_f sums squared "
            "loads, so the worst single motor can get worse."
        )
    return out


def write_report(out: Path, stats: dict, fig: Path | None, rows: list) -> None:
    c, t, g = stats["counts"], stats["timing"], stats["gradients"]
    n = c["starts"]
    w = stats["weightings"]
    cols = list(VARIANTS)
    lines = [
        "# Drill lift: torque-aware reconfiguration (paper Sec. VI-B)",
        "",
        f"{n} random start poses of the {stats['mass']:g} kg drill ({stats['scene']}) on the far part "
        "of the table (x > 0.1 m in the table frame, heading within +-0.8 rad; each has a grasp IK), "
        "seeded. Every lift (101 waypoints, 100 CHOMP iterations, through the planners' functions "
        "on the drill task) is checked at every waypoint: the joint torques holding the drill and "
        "the arm's own links (libbarrett's inertials) are mapped to motor torques through the WAM's "
        "cable transmissions (libbarrett's j2mp) and compared with each motor's continuous torque "
        "(Barrett's specification); a lift is feasible when every motor load is at most 1. "
        "Collisions are checked exactly (coal). The lift's goal holds the drill at load "
        f"{stats['goal_load']:.2f}. "
        "Sources: data/robots/wam_drives.yaml and data/robots/README.md.",
        "",
        "Reconfiguration frees the start on the table plane with the start cost (16), "
        "beta_f u_f + beta_d u_d: **ours**, u_f = the sum of squared motor loads with the arm's weight "
        f"(beta_f = {w['ours'][0]:g}, beta_d = {w['ours'][1]:g}); the same with **beta_f = 0** (an "
        "ablation); **the paper's** (17), u_f = ||J^T F||^2, the drill's weight alone in raw joint "
        f"torques (beta_f = {w['paper'][0]:g}, beta_d = {w['paper'][1]:g}). The paper's u_d prices "
        "translation only; the last two columns price a turn as well, u_d = sqrt(|dp|^2 + (rho "
        f"dtheta)^2) with rho = {w['ours_turn'][2]:g} m per rad (beta_d = {w['ours_turn'][1]:g}).",
        "",
        "Without reconfiguration the drill stays where it lies: the lift from the least-loaded of 8 "
        "grasp IK solutions (**as grasped**: the fixed-start algorithm), or from the grasp posture "
        "CHOMP finds in the arm's null space with u_f as start cost (**posture**). As grasped, "
        f"{c['infeasible_as_grasped']} of {n} lifts exceed a motor's continuous torque; from the "
        f"optimized posture, {c['infeasible_posture']}. The baseline takes the better of the two for "
        f"every start: **{c['infeasible_without']} of {n}** lifts are over a limit without reconfiguration.",
        "",
        "| after reconfiguration | " + " | ".join(NAMES[k] for k in cols) + " |",
        "|---|" + "---|" * len(cols),
        f"| feasible, of the {c['infeasible_without']} infeasible without | "
        + " | ".join(str(c[f"fixed_{k}"]) for k in cols)
        + " |",
        f"| over a limit, of the {n - c['infeasible_without']} feasible without | "
        + " | ".join(str(c[f"broken_{k}"]) for k in cols)
        + " |",
        f"| collision-free lifts, of {n} (without: {c['collision_free_without']}) | "
        + " | ".join(str(c[f"collision_free_{k}"]) for k in cols)
        + " |",
        "| median slide before the lift (cm) | "
        + " | ".join(f"{100 * stats['median_moved_m'][k]:.0f}" for k in cols)
        + " |",
        "| median turn (deg) | "
        + " | ".join(f"{np.degrees(stats['median_turned_rad'][k]):.0f}" for k in cols)
        + " |",
        f"| median worst motor load of the lift (without: {stats['median_load']['without']:.2f}) | "
        + " | ".join(f"{stats['median_load'][k]:.2f}" for k in cols)
        + " |",
        "",
        "What this shows (each sentence decided by the numbers above): " + " ".join(findings(stats, rows)),
        "",
        "The same counts for heavier drills (the same seeded start poses; the goal's load in brackets): "
        "feasible after reconfiguration, of those over a limit without (made infeasible in brackets):",
        "",
        "| drill | over a limit without | " + " | ".join(NAMES[k] for k in cols if k != "paper") + " |",
        "|---|---|" + "---|" * (len(cols) - 1),
        *(
            f"| {h['mass']:g} kg ({h['goal_load']:.2f}) | {h['infeasible_without']} of {n} | "
            + " | ".join(f"{h[f'fixed_{k}']} ({h[f'broken_{k}']})" for k in cols if k != "paper")
            + " |"
            for h in stats["heavier"]
        ),
        "",
        "The starts over a limit without reconfiguration (table frame; loads are the worst motor's "
        "over the whole lift):",
        "",
        "| start (x m, y m, theta rad) | load without | load after (ours) | end pose | slid | turned |",
        "|---|---|---|---|---|---|",
    ]
    for r in rows:
        if r["without"]["feasible"]:
            continue
        o = r["ours"]
        lines.append(
            "| ({:.2f}, {:.2f}, {:.2f}) | {:.2f} (motor {}) | {:.2f} (motor {}) | ({:.2f}, {:.2f}, {:.2f}) "
            "| {:.0f} cm | {:.0f} deg |".format(
                *r["start"],
                r["without"]["load"],
                r["without"]["motor"] + 1,
                o["load"],
                o["motor"] + 1,
                *o["end_pose"],
                100 * o["moved_m"],
                np.degrees(o["turned_rad"]),
            )
        )
    if g is not None:
        lines += [
            "",
            "## Gradients of u_f: exact (kinematic Hessian) against finite differences",
            "",
            "| u_f | largest relative difference | exact (us) | finite differences (us) |",
            "|---|---|---|---|",
        ]
        for k, label in (("ours", "ours"), ("paper", "the paper's (17)")):
            lines.append(
                f"| {label} | {g[k]['max_rel_diff']:.1e} | {g[k]['exact_us']:.0f} | {g[k]['fd_us']:.0f} |"
            )
    if t is not None:
        lines += [
            "",
            f"## CHOMP timing (one run: {t['repeats']} interleaved pairs of 100-iteration runs, medians)",
            "",
            "| | per iteration (ms) | 100 iterations (ms) |",
            "|---|---|---|",
            f"| plain single-goal CHOMP | {t['iter_ms_plain']:.3f} | {t['hundred_ms_plain']:.1f} |",
            f"| with the table-plane constraint and the start cost (16) | {t['iter_ms_constrained']:.3f} | "
            f"{t['hundred_ms_constrained']:.1f} |",
            "| ratio (median of the pairs; quartiles "
            f"{t['ratio_quartiles'][0]:.2f}-{t['ratio_quartiles'][1]:.2f}) | {t['ratio']:.2f} | "
            f"{t['ratio']:.2f} |",
            "| the paper | 30 -> 38 (x1.27) | 3100 -> 3900 (x1.26) |",
        ]
    if fig is not None:
        lines += ["", f"![weightings]({fig.name})"]
    lines += [
        "",
        "The robot is `arms`: two WAMs on a fixed torso, not a faithful ARM-S (data/robots/README.md). "
        f"Wall time {stats['wall_s']:.0f} s.",
    ]
    write_text_atomic(out / "report.md", "\n".join(lines) + "\n")
