#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Writes docs/results.md from the JSON summaries tools/reproduce made (each table beside the
paper's numbers). Usage: results_md.py WORKDIR OUT.md   (WORKDIR holds the *.json, bench.txt,
commands.txt files named by tools/reproduce)."""
import json
import os
import sys

# The paper's tables 2 and 3 (N = 15, mean +- std over successful trials).
PAPER = {
    "paper-s1": {
        "nominal": ("6.750 ± 0.000", "-0.240 ± 0.166", "1.75 ± 1.07", "14.40 ± 0.00", "15/15 (100%)"),
        "circular": ("6.811 ± 0.031", "0.080 ± 0.044", "0.00 ± 0.00", "16.20 ± 1.06", "7/15 (47%)"),
        "elliptical": ("6.828 ± 0.054", "0.054 ± 0.017", "0.00 ± 0.00", "15.30 ± 0.84", "11/15 (73%)"),
    },
    "paper-s2": {
        "nominal": ("11.900 ± 0.000", "-0.170 ± 0.169", "1.57 ± 1.09", "24.70 ± 0.00", "15/15 (100%)"),
        "circular": ("11.947 ± 0.032", "0.130 ± 0.067", "0.00 ± 0.00", "25.76 ± 0.95", "5/15 (33.3%)"),
        "elliptical": ("12.033 ± 0.074", "0.075 ± 0.057", "0.00 ± 0.00", "25.57 ± 0.55", "12/15 (80%)"),
    },
}
NAMES = ("nominal", "circular", "elliptical")
CAL = "calibrated, not printed: qp_weight [1, 0.3], N = {}"
PLUS = ("circular-plus", "elliptical-plus")  # beyond the paper (docs/safety.md)


def pm(stat, decimals):
    if not stat or stat.get("n", 0) == 0 or stat["mean"] is None:
        return "n/a"
    return f"{stat['mean']:.{decimals}f} ± {stat['std']:.{decimals}f}"


def rate(c):
    pct = 100.0 * c["success"] / c["trials"] if c["trials"] else 0.0
    txt = f"{pct:.0f}%" if abs(pct - round(pct)) < 1e-9 else f"{pct:.1f}%"
    return f"{c['success']}/{c['trials']} ({txt})"


def row(label, c):
    return (f"| {label} | {pm(c['path_length_m'], 3)} | {pm(c['min_signed_distance_m'], 3)} | "
            f"{pm(c['violation_time_s'], 2)} | {pm(c['completion_time_s'], 2)} | {rate(c)} |")


def load(workdir, name):
    path = os.path.join(workdir, name)
    if not os.path.exists(path):
        return None
    with open(path) as f:
        return json.load(f)


def comparison(scenario, runs):
    """runs: list of (label, json) beside the paper."""
    out = ["| Method | Source | Path Length [m] | Minimum Signed Distance [m] | Safety Violation Time [s] | "
           "Completion Time [s] | Success Rate |",
           "|---|---|---|---|---|---|---|"]
    for name in NAMES:
        label = None
        for _, data in runs:
            if data and name in data["controllers"]:
                label = data["controllers"][name]["label"]
        p = PAPER[scenario][name]
        out.append(f"| {label} | paper, N = 15 | " + " | ".join(p) + " |")
        for src, data in runs:
            if data and name in data["controllers"]:
                out.append(row(label, data["controllers"][name]).replace(f"| {label} |", f"| | {src} |", 1))
    return "\n".join(out)


def extra(data, names=NAMES):
    out = ["| Method | Min signed distance, all trials [m] (min) | Violation time, all [s] | Trials with violation | "
           "Min signed distance to inflated margin, all [m] (min) | Inflated-margin violation time, all [s] | "
           "Deadlocks | QP-infeasible steps | Wall contacts |",
           "|---|---|---|---|---|---|---|---|---|"]
    for name in names:
        c = data["controllers"].get(name)
        if not c:
            continue
        a, i = c["min_signed_distance_all_m"], c["min_signed_distance_inflated_all_m"]
        out.append(f"| {c['label']} | {pm(a, 3)} ({a['min']:.3g}) | {pm(c['violation_time_all_s'], 2)} | "
                   f"{c['trials_with_violation']} | {pm(i, 3)} ({i['min']:.3f}) | "
                   f"{pm(c['violation_time_inflated_all_s'], 2)} | {c['deadlocks']} | {c['qp_infeasible_steps']} | "
                   f"{c['wall_contacts']} |")
    return "\n".join(out)


def beyond(runs):
    """The paper's controllers and ours side by side (rows of every controller present)."""
    out = ["| Method | Source | Path Length [m] | Minimum Signed Distance [m] | Safety Violation Time [s] | "
           "Completion Time [s] | Success Rate |",
           "|---|---|---|---|---|---|---|"]
    for name in NAMES + PLUS:
        for src, data in runs:
            c = data["controllers"].get(name) if data else None
            if c:
                out.append(row(c["label"], c).replace(f"| {c['label']} |", f"| {c['label']} | {src} |", 1))
    return "\n".join(out)


def beyond_summary(s1_1k, s2_1k):
    if not all(n in d["controllers"] for d in (s1_1k, s2_1k) for n in PLUS):
        return ""
    parts = []
    for label, d in (("scenario 1", s1_1k), ("scenario 2", s2_1k)):
        nominal = d["controllers"]["nominal"]["path_length_m"]["mean"]
        for n in PLUS:
            c = d["controllers"][n]
            parts.append(f"{c['label']} in {label}: {rate(c)}, mean path {c['path_length_m']['mean']:.3f} m = "
                         f"{c['path_length_m']['mean'] / nominal:.3f} x nominal, {c['trials_with_violation']} "
                         f"trials inside a physical radius, {c['qp_infeasible_steps']} infeasible ticks, "
                         f"{c['wall_contacts']} wall contacts")
    return ("Targets: success >= 99 %, zero time inside a physical radius, mean path <= 1.15 x the "
            "nominal path, over 1000 trials of each scenario. Measured: " + "; ".join(parts) + ".\n")


def plant_table(runs):
    """The same study on the ideal plant and on the MuJoCo robot: runs = [(source, json)]."""
    out = ["| Method | Plant | Path Length [m] | Completion Time [s] | Success Rate | Min Signed Distance, all [m] (min) | "
           "Trials Inside a Physical Radius | Trials with Contact | Contacts | Deepest Contact [mm] | Robust Margin, median [m] |",
           "|---|---|---|---|---|---|---|---|---|---|---|"]
    for name in NAMES + PLUS:
        for src, data in runs:
            c = data["controllers"].get(name) if data else None
            if not c:
                continue
            a = c["min_signed_distance_all_m"]
            contact = c.get("trials_with_contact", 0)
            count = c.get("contacts", 0)
            depth = 1000.0 * (c.get("contact_depth_max_m") or 0.0)
            mujoco = "contacts" in c and "mujoco" in data.get("scenario", "")
            contacts = (f"{contact} | {count} | {depth:.1f}" if mujoco else "- | - | -")
            margins = sorted(t.get("robust_margin_m") or 0.0 for t in c["per_trial"])
            margin = margins[len(margins) // 2] if margins else 0.0
            out.append(f"| {c['label']} | {src} | {pm(c['path_length_m'], 3)} | {pm(c['completion_time_s'], 2)} | "
                       f"{rate(c)} | {pm(a, 3)} ({a['min']:.3g}) | {c['trials_with_violation']} | {contacts} | "
                       f"{margin:.3f} |")
    return "\n".join(out)


def pct(c):
    return 100.0 * c["success"] / c["trials"]


def discussion(s1_15, s1_1k, s2_15, s2_1k, s2r_1k, e1):
    c1, e1k = s1_1k["controllers"]["circular"], s1_1k["controllers"]["elliptical"]
    c2, e2k = s2_1k["controllers"]["circular"], s2_1k["controllers"]["elliptical"]
    worst = min(s1_1k["controllers"][n]["min_signed_distance_all_m"]["min"] for n in ("circular", "elliptical"))
    worst2 = min(s2_1k["controllers"][n]["min_signed_distance_all_m"]["min"] for n in ("circular", "elliptical"))
    viol = sum(d["controllers"][n]["trials_with_violation"] for d in (s1_1k, s2_1k) for n in ("circular", "elliptical"))
    infl = s2_1k["controllers"]["elliptical"]["min_signed_distance_inflated_all_m"]["min"]
    inflc = s2_1k["controllers"]["circular"]["min_signed_distance_inflated_all_m"]["min"]
    qp = s2_1k["controllers"]["elliptical"]["qp_infeasible_steps"]
    failed = undeadlocked = 0
    for d in (s1_1k, s2_1k):
        for n in ("circular", "elliptical"):
            for t in d["controllers"][n]["per_trial"]:
                failed += 0 if t["success"] else 1
                undeadlocked += 1 if not t["success"] and not t["deadlock"] else 0
    lines = ["## What agrees with the paper, what does not, and why\n"]
    lines.append(
        f"- **Safety (agrees).** Neither CBF enters the physical radius in any of the 2 x 1000 trials "
        f"({viol} trials with a violation; violation time 0.00 in every row). The smallest signed distance over "
        f"all trials is {worst:.2g} m in scenario 1 and {worst2:.2g} m in scenario 2: deadlocked robots rest on the "
        "barrier's zero level to within float32 rounding (docs/sim.md section 5). Nominal control collides in "
        "most layouts, as in the paper.")
    lines.append(
        f"- **Elliptical beats circular (agrees in direction, not in size).** At N = 1000: scenario 1 "
        f"{pct(e1k):.1f}% vs {pct(c1):.1f}% (paper 73% vs 47%), scenario 2 {pct(e2k):.1f}% vs {pct(c2):.1f}% "
        "(paper 80% vs 33.3%). Our success rates are lower, mostly for the elliptical CBF. The paper's N = 15 "
        "gives binomial 95% intervals of about +-25 percentage points, and its geometry is unknown: the "
        "obstacles here sit on the nominal path (so an unperturbed layout is a head-on encounter, the deadlock "
        "case), which is our reading of 'driving in a straight line around two obstacles'. The size of the gap "
        "is explained below (\"Why the ellipse gap does not reproduce as printed\"). Failed trials "
        f"without a deadlock: {undeadlocked} of {failed} (both scenarios, both CBFs); in scenario 2, "
        f"{c2.get('deadlocks_recovered', 0)} (circular) and {e2k.get('deadlocks_recovered', 0)} (elliptical) "
        "deadlocked trials still succeeded, released when the margins deflated.")
    nominal = s1_15["controllers"]["nominal"]
    lines.append(
        f"- **Nominal rows (explained).** Our exact zero-order-hold plant gives "
        f"{nominal['path_length_m']['mean']:.3f} m / {nominal['completion_time_s']['mean']:.2f} s in scenario 1 "
        "against the paper's 6.750 m / 14.40 s; the semi-implicit Euler plant gives "
        + (f"{e1['controllers']['nominal']['path_length_m']['mean']:.3f} m / "
           f"{e1['controllers']['nominal']['completion_time_s']['mean']:.2f} s" if e1 else "the paper's figures")
        + ", i.e. the paper's simulation most likely used that step. The nominal minimum distances and violation "
        "times differ from the paper's because they depend only on where the perturbed obstacles land relative "
        "to the path (our N = 1000 rows give the distribution; the paper's 15 draws are not reproducible).")
    lines.append(
        f"- **Inflated margin (reported, not in the paper).** When the jackhammer starts, every obstacle grows "
        "by d_base at once, and a robot already closer than r + d_base is inside the new margin by construction "
        f"(the paper says so). Minimum signed distance to the inflated margin: {inflc:.3f} m (circular), "
        f"{infl:.3f} m (elliptical). The filter then has rows it cannot satisfy with the actuator limits: "
        f"{qp} QP-infeasible ticks (elliptical, scenario 2, summed over 1000 trials). There, and inside a "
        "margin whenever the QP's command would close in on a physical radius, the filter drops no rows: its "
        "physical fallback brakes straight, turns in place and leaves the margin along a ray that leads away "
        "from every obstacle (docs/safety.md), and the physical radius is still never entered. The paper "
        "reports that its QP stayed feasible; its scenario-2 timing is not given. Rows this fallback changes "
        "against the QP's own fallback of dropping the least critical rows (1000 trials, seed 1): only "
        "scenario 2's circular and elliptical rows, whose robots leave the margin instead of pushing on. "
        f"Success is {100 * c2['success_rate']:.1f} % (circular) and {100 * e2k['success_rate']:.1f} % "
        "(elliptical), against 30.8 % and 39.6 % with dropped rows; paths are "
        f"{c2['path_length_m']['mean']:.2f} m and {e2k['path_length_m']['mean']:.2f} m against 11.91 m; "
        f"the elliptical robot touches a wall {e2k['wall_contacts']} times, because the paper's controllers "
        "are not given the walls. Scenario 1 and the nominal rows do not change.")
    if s2r_1k:
        lines.append(
            "- **Detector.** The paper's detector, run literally over our synthetic jackhammer (seed 1), switches ON 0.2 s "
            "after the 3 s onset and releases only at about 10.4 s, when the envelope window is free of the burst "
            "(its OFF rule needs low SNR and low periodicity together); the robust detector releases at 9.3 s. "
            "Closed-loop results are nearly the same with either, because both hold the margins through the "
            "first encounter and release before the second. Figure: docs/figures/s2_detector.png.")
    return "\n".join(lines) + "\n"


def pp(x):
    return f"{100 * x:.1f} %"


def ellipse_gap(gap, s1, s2, k1, k2):
    """The section that explains the ellipse gap, from tools/study/ellipse_gap.py's numbers."""
    n = gap["trials"]
    v0 = gap["v0_mps"]
    wc = gap["calibrated_w_omega"]
    ang = gap["critical_angle_deg"]
    off = gap["offsets"]
    c1, e1 = (s1["controllers"][c] for c in ("circular", "elliptical"))
    c2, e2 = (s2["controllers"][c] for c in ("circular", "elliptical"))
    L = ["## Why the ellipse gap does not reproduce as printed\n"]
    L.append(
        f"Under the printed reading our circle matches the paper within its sampling noise and our ellipse does "
        f"not: {pct(c1):.1f} % vs {pct(e1):.1f} % in scenario 1 (paper 47 % vs 73 %), {pct(c2):.1f} % vs "
        f"{pct(e2):.1f} % in scenario 2 (paper 33 % vs 80 %). This section explains why, checks the explanation "
        "against the simulator, and shows the one reading we found that reproduces the paper. Its numbers and "
        "figures come from `tools/study/ellipse_gap.py` (run by `tools/reproduce`; command below), on "
        f"paper-s1 and paper-s2 at N = {n}, seed {gap['seed']}.\n")
    L.append(
        "**The default is the printed reading.** The paper's eq. (qp_constraints) minimises "
        "(u - u_nom)^T (u - u_nom): no weight. `[controller] qp_weight` therefore defaults to [1, 1], and every "
        "row marked \"ours\" uses it. `qp_weight = [1, 0.3]` is a fit to the paper's results, not a reading of "
        "its text, so it is offered beside the printed rows, labelled \"calibrated, not printed\", and never "
        "replaces them. The beyond-paper controllers do not depend on the choice (figure below).\n")
    L.append("### A critical offset decides each encounter\n")
    L.append(
        "- **What the QP does near a barrier.** With one row L_g h2 u >= b active, the QP's optimum is "
        "u = u_nom + lambda W^-1 (L_g h2)^T with lambda >= 0 and W = diag(w_a, w_omega). L_g h2 = "
        "[g_along, v g_across] (docs/math.md). With psi the angle between the heading and the inward normal "
        "-grad h1, g_along = -|grad h1| cos psi and g_across = |grad h1| sin psi: the correction brakes by "
        "lambda |grad h1| cos psi / w_a and steers away by lambda v |grad h1| sin psi / w_omega. The nominal "
        "command is about zero there (at v_des, heading for the goal), so dtheta / (-dv) = (w_a / w_omega) v "
        "tan psi. At 0.5 m/s it mostly brakes, and as v goes to 0 the "
        "steering column v g_across vanishes: a robot that comes to rest in front of a barrier stays there. "
        "Deadlock is an exact equilibrium of the paper's controllers.")
    L.append(
        "- **Slide past or stop.** While the robot brakes next to the barrier its position hardly changes, so "
        "turning the heading by dtheta turns psi by dtheta. Integrating cot psi dpsi = (w_a / w_omega) v (-dv) "
        "from first contact (psi0, v0) to rest gives sin psi_rest = sin psi0 exp((w_a / w_omega) v0^2 / 2). "
        "In this model the robot turns tangent (psi = 90 deg) and slides past before it stops when "
        "sin psi0 >= sin psi* = exp(-(w_a / w_omega) v0^2 / 2). At v0 = v_des = "
        f"{v0:g} m/s: psi* = {ang['1.0']:.1f} deg at the printed weight, {ang[str(wc)]:.1f} deg at "
        f"w_omega = {wc:g}. The model has no c1, c2 or obstacle size in it.")
    L.append(
        "- **From angle to offset.** Driving straight at lateral offset y from an obstacle's centre, the robot "
        "meets the barrier at a psi0 set by y and the shape. Circle: sin psi0 = y / r, so y* = r sin psi*. "
        "Goal-aligned ellipse (A = aspect r along the path, B = r across it): tan psi0 = aspect s / sqrt(1 - s^2) "
        "with s = y / r, so y* = r t / sqrt(aspect^2 + t^2) with t = tan psi*.")
    L.append(
        f"- **From offset to success.** Each centre shifts by U(-{gap['center_factor']:g} r, "
        f"{gap['center_factor']:g} r) per axis, so an obstacle is passed when |y| > y*, with probability "
        f"1 - y* / ({gap['center_factor']:g} r). With two obstacles passed independently: success = "
        f"(1 - y* / ({gap['center_factor']:g} r))^2.\n")
    L.append(
        "Against the simulator: the **derived** y* is the formula above; the **measured** y* is found by "
        "bisection on single-obstacle runs of paper-s1 (one obstacle at (3.5, 2.75 + y), no perturbation, "
        "14 halvings of [0, 2r]); **simulated** is the Monte Carlo rate with both obstacles perturbed.\n")
    L.append("| Barrier | w_omega | y* / r, derived | y* / r, measured | success from derived y* | "
             "success from measured y* | success, simulated |")
    L.append("|---|---|---|---|---|---|---|")
    for o in off:
        shape = "circle" if o["controller"] == "circular" else f"ellipse, aspect {o['aspect']:g}"
        L.append(f"| {shape} | {o['w_omega']:g} | {o['y_model_over_r']:.3f} | {o['y_measured_over_r']:.3f} | "
                 f"{pp(o['rate_model'])} | {pp(o['rate_measured_offset'])} | {pp(o['rate_simulated'])} |")
    printed = [o for o in off if o["w_omega"] == 1.0 and (o["aspect"] in (None, 1.8))]
    worst_printed = max(abs(o["rate_measured_offset"] - o["rate_simulated"]) for o in printed)
    worst_all = max(abs(o["rate_measured_offset"] - o["rate_simulated"]) for o in off)
    circle_model = max(abs(o["y_model_over_r"] - o["y_measured_over_r"]) for o in off if o["controller"] == "circular")
    L.append("")
    L.append(
        f"- With the measured offsets, (1 - y*/2r)^2 predicts the simulated rate within "
        f"{100 * worst_printed:.1f} percentage points for the circle and the printed ellipse (ctest "
        f"`sil_critical_offset` requires 3), and within {100 * worst_all:.1f} points over every row, up to "
        "aspect 4. Passing is decided encounter by encounter, by the lateral offset alone.")
    L.append(
        f"- The derived offset is right for the circle (within {circle_model:.3f} r at both weights; also checked "
        "by `sil_critical_offset`) but too large for ellipses, the more so the longer the ellipse. At an "
        "ellipse's end the normal turns quickly along the path (radius of curvature B^2 / A = r / aspect), so the "
        "robot's own motion while it brakes turns psi as well, which the one-line model leaves out. The "
        "ellipse's advantage is still geometric: its normal meets a straight approach at a larger angle, and "
        "more of the offsets clear psi*.")
    sens = gap.get("sensitivity", [])
    if sens:
        L.append(
            "- Parameters the model leaves out do not move the rates; the speed, which it keeps, does (each row "
            "changes one value of paper-s1; the perturbation scales with r):\n")
        L.append("| Change | circle: derived / from measured y* / simulated | "
                 "ellipse: derived / from measured y* / simulated |")
        L.append("|---|---|---|")
        names = {"c1": "c1", "c2": "c2", "radius_m": "r [m]", "v_des_mps": "v_des [m/s]"}
        for row in sens:
            cells = [" / ".join(pp(row[c][k]) for k in ("rate_model", "rate_measured_offset", "rate_simulated"))
                     for c in ("circular", "elliptical")]
            L.append(f"| {names[row['parameter']]} = {row['value']:g} | {cells[0]} | {cells[1]} |")
        L.append("")
    L.append("### The paper's counts under each reading\n")
    L.append(
        "If our simulated rate p were the paper's, how likely are its counts out of 15? Binomial "
        "probabilities of at least (and at most) the paper's count:\n")
    L.append("| Scenario, barrier | paper | printed: p | P(>= count) | P(<= count) | calibrated: p | P(>= count) | "
             "P(<= count) |")
    L.append("|---|---|---|---|---|---|---|---|")
    op, oc = gap["odds_printed"], gap["odds_calibrated"]
    for key in ("paper-s1/circular", "paper-s1/elliptical", "paper-s2/circular", "paper-s2/elliptical"):
        a, b = op[key], oc[key]
        scen, ctrl = key.split("/")
        L.append(f"| {scen}, {ctrl} | {a['count']}/15 | {pp(a['rate'])} | {a['p_at_least']:.3g} | "
                 f"{a['p_at_most']:.3g} | {pp(b['rate'])} | {b['p_at_least']:.3g} | {b['p_at_most']:.3g} |")
    a, b = op["both/elliptical"], oc["both/elliptical"]
    L.append(f"| both scenarios, elliptical | {a['count']}/30 | | {a['p_at_least']:.2g} | | | "
             f"{b['p_at_least']:.2g} | |")
    L.append("")
    def unlikely(odds, key):  # the paper's count is in a 5 % tail of our rate's binomial
        return min(odds[key]["p_at_least"], odds[key]["p_at_most"]) < 0.05

    keys = ("paper-s1/circular", "paper-s1/elliptical", "paper-s2/circular", "paper-s2/elliptical")
    for label, odds, both in (("printed", op, a), ("calibrated", oc, b)):
        odd = [k.replace("paper-s", "scenario ").replace("/", ", ") for k in keys if unlikely(odds, k)]
        least = min(keys, key=lambda k: min(odds[k]["p_at_least"], odds[k]["p_at_most"]))
        L.append(f"- **{label.capitalize()} reading**: " +
                 (f"the paper's count lies in a 5 % tail for {'; '.join(odd)}" if odd else
                  "every one of the paper's counts is an ordinary draw (no 5 % tail)") +
                 f"; the ellipse's two counts together: P = {both['p_at_least']:.2g}. Least likely: "
                 f"{least.replace('paper-s', 'scenario ').replace('/', ', ')} "
                 f"({min(odds[least]['p_at_least'], odds[least]['p_at_most']):.2g} in its tail).")
    L.append("")
    L.append("### Cheaper steering reproduces the paper's ellipse\n")
    for png, title in (("docs/figures/weight_study.png", "Success against the QP weight on steering"),
                       ("docs/figures/weight_study_plus.png", "The -plus controllers against the QP weight")):
        if png not in gap["figures"]:
            continue
        rel = os.path.relpath(png, "docs")  # gap["figures"] is relative to the repository; results.md is in docs/
        if png.endswith("weight_study.png"):
            L.append(
                f"Success against w_omega (w_a = 1), {n} trials per point; dashed: the critical-offset model "
                "with measured offsets (scenario 1); stars: the paper's N = 15 rates, at the printed weight "
                f"and, faint, at {wc:g} (`{png}`, also `.svg`):\n\n![{title}]({rel})\n")
            ck1, ek1 = (k1["controllers"][c] for c in ("circular", "elliptical"))
            ck2, ek2 = (k2["controllers"][c] for c in ("circular", "elliptical"))
            nom = s1["controllers"]["nominal"]["path_length_m"]["mean"]
            L.append(
                f"At w_omega = {wc:g} (the calibrated rows of the tables above, N = 1000): scenario 1 "
                f"{pct(ck1):.1f} % / {pct(ek1):.1f} % (paper 47 % / 73 %), successful paths "
                f"{ck1['path_length_m']['mean']:.3f} / {ek1['path_length_m']['mean']:.3f} m, longer than the "
                f"nominal {nom:.3f} m as in the paper (6.811 / 6.828 m); the ellipse's minimum distance "
                f"{ek1['min_signed_distance_m']['mean']:.3f} m below the circle's "
                f"{ck1['min_signed_distance_m']['mean']:.3f} m (paper 0.054 / 0.080 m); the ellipse faster, "
                f"{ek1['completion_time_s']['mean']:.2f} s against {ck1['completion_time_s']['mean']:.2f} s "
                f"(paper 15.30 / 16.20 s). Scenario 2: {pct(ck2):.1f} % / {pct(ek2):.1f} % (paper 33 % / 80 %). "
                "Cheaper steering lets a braking robot turn further before it stops (psi* falls), which helps "
                "the ellipse most because its normal angles are larger to start with. Trials inside a physical "
                "radius at any weight of the study, paper controllers: "
                f"{sum(sum(gap['weights']['violations'][sc][c]) for sc in ('paper-s1', 'paper-s2') for c in ('circular', 'elliptical'))}"
                ".\n")
        else:
            viol = sum(sum(v) for sc in gap["weights"]["violations"].values() for v in sc.values())
            w = gap["weights"]["w_omega"]
            rates_plus = [p for sc in ("paper-s1", "paper-s2") for c in ("circular-plus", "elliptical-plus")
                          for p in gap["weights"][sc][c]]

            def span(sc, i):
                t = [gap["weights"]["time_s"][sc][c][i] for c in ("circular-plus", "elliptical-plus")]
                return f"{min(t):.1f}-{max(t):.1f} s"

            L.append(
                "The beyond-paper controllers resolve deadlocks (docs/safety.md), so the weight does not decide "
                "success: " + ("every trial succeeds at every weight in both scenarios" if min(rates_plus) == 1.0 else
                   f"at least {pp(min(rates_plus))} at every weight in both scenarios") + f", with {viol} trials "
                "inside a physical radius over the whole study. What the weight still changes is how they pass: "
                f"from w_omega = {w[0]:g} to {w[-1]:g} the mean completion time goes from {span('paper-s1', 0)} "
                f"to {span('paper-s1', -1)} in scenario 1 and from {span('paper-s2', 0)} to "
                f"{span('paper-s2', -1)} in scenario 2 (`{png}`, also `.svg`):\n\n![{title}]({rel})\n")
    return "\n".join(L) + "\n"


def main():
    if len(sys.argv) != 3:
        sys.exit("usage: results_md.py WORKDIR OUT.md")
    work, out_path = sys.argv[1], sys.argv[2]
    s1_15, s1_1k = load(work, "s1-n15.json"), load(work, "s1-n1000.json")
    s2_15, s2_1k = load(work, "s2-n15.json"), load(work, "s2-n1000.json")
    s2r_15, s2r_1k = load(work, "s2-robust-n15.json"), load(work, "s2-robust-n1000.json")
    e1, e2 = load(work, "s1-euler-n15.json"), load(work, "s2-euler-n15.json")
    k1_15, k1_1k = load(work, "s1-calibrated-n15.json"), load(work, "s1-calibrated-n1000.json")
    k2_15, k2_1k = load(work, "s2-calibrated-n15.json"), load(work, "s2-calibrated-n1000.json")
    k2r_15, k2r_1k = load(work, "s2-robust-calibrated-n15.json"), load(work, "s2-robust-calibrated-n1000.json")
    gap = load(work, "gap.json")
    if not all((s1_15, s1_1k, s2_15, s2_1k)):
        sys.exit(f"results_md.py: {work}: missing the paper-scenario summaries")
    with open(os.path.join(work, "commands.txt")) as f:
        commands = f.read().rstrip()
    with open(os.path.join(work, "bench.txt")) as f:
        bench = f.read().rstrip()
    with open(os.path.join(work, "meta.txt")) as f:
        meta = f.read().rstrip()

    md = []
    md.append("# Results: the paper's simulation study, reproduced\n")
    md.append("Generated by `tools/reproduce` (do not edit by hand; rerun it). " + meta + "\n")
    md.append("Our rows come from `earshot-sim run` on `sim_host/scenarios/paper-s1.toml` and `paper-s2.toml` "
              "(geometry chosen as in docs/scenarios.md), the firmware control loop (`firmware/app`) on the "
              "simulated plant integrated exactly under a zero-order hold (docs/sim.md), the paper's controller "
              "parameters (table 1) and, for scenario 2, the paper's detector run over a synthetic jackhammer "
              "sounding from 3 s to 9 s. Mean ± std (population std, divide by n) over successful trials, as in "
              "the paper. **Distances and violation times are against the physical radius**; the inflated-margin "
              "figures are in the second table of each scenario. Trial t perturbs the obstacle centres by "
              "U(-2r, 2r) per axis from a seed derived from (study seed 1, t); all three controllers see the "
              "same layouts.\n")
    md.append("Rows marked **ours** are the printed reading: the QP cost is the paper's (u - u_nom)^T (u - u_nom), "
              "`[controller] qp_weight = [1, 1]`, the default. Rows marked **calibrated, not printed** use "
              "`qp_weight = [1, 0.3]`, a weight the paper does not state, fitted to its results; the section "
              "\"Why the ellipse gap does not reproduce as printed\" says why it is offered and why it is not the "
              "default.\n")
    md.append("## Scenario 1: static obstacles, straight line\n")
    md.append(comparison("paper-s1", [("ours, N = 15", s1_15), ("ours, N = 1000", s1_1k),
                                      (CAL.format(15), k1_15), (CAL.format(1000), k1_1k)]) + "\n")
    md.append("Over all 1000 trials (successful or not), and against the inflated margin (equal to the physical "
              "radius here: d_base = 0):\n")
    md.append(extra(s1_1k) + "\n")
    md.append("## Scenario 2: audio-inflated obstacles, six waypoints\n")
    md.append(comparison("paper-s2", [("ours, N = 15", s2_15), ("ours, N = 1000", s2_1k),
                                      (CAL.format(15), k2_15), (CAL.format(1000), k2_1k)]) + "\n")
    md.append("Over all 1000 trials, and against the inflated margin r + d_base z(t):\n")
    md.append(extra(s2_1k) + "\n")
    if s2r_15 and s2r_1k:
        md.append("### Scenario 2 with the robust detector (the product default)\n")
        md.append(comparison("paper-s2", [("ours, robust, N = 15", s2r_15), ("ours, robust, N = 1000", s2r_1k),
                                          ("robust, " + CAL.format(15), k2r_15),
                                          ("robust, " + CAL.format(1000), k2r_1k)]) + "\n")
        md.append(extra(s2r_1k) + "\n")
    if e1 and e2:
        md.append("### The integrator explains the nominal rows\n")
        md.append("The paper's nominal figures (6.750 m / 14.40 s in scenario 1) are what a semi-implicit Euler step "
                  "(v += a dt, then p += v dt with the new v) gives at dt = 0.1 s; the exact zero-order-hold "
                  "solution travels v dt / 2 = 0.025 m further by the tick that reaches the goal, and reaches it "
                  "one tick later. The same study with `[plant] integrator = \"semi-implicit-euler\"` (N = 15):\n")
        md.append(comparison("paper-s1", [("ours, Euler plant, N = 15", e1)]) + "\n")
        md.append(comparison("paper-s2", [("ours, Euler plant, N = 15", e2)]) + "\n")
    md.append(discussion(s1_15, s1_1k, s2_15, s2_1k, s2r_1k, e1))
    if gap and k1_1k and k2_1k:
        md.append(ellipse_gap(gap, s1_1k, s2_1k, k1_1k, k2_1k))
    if all(n in s1_1k["controllers"] for n in PLUS):
        md.append("## Beyond the paper: deadlock resolution, safe inflation, never infeasible, walls\n")
        md.append("`circular-plus` and `elliptical-plus` are the paper's barriers with the additions of "
                  "docs/safety.md: walls as capsule barriers (clearance 0.15 m), the inflation governor "
                  "(|dz/dt| <= 2 /s, grows only while the robot stays in the growing safe set, the barrier's "
                  "time derivative in the constraint), the relaxation chain with recovery, the deadlock "
                  "resolver, and ellipses that end one reach tolerance short of the waypoint. Same layouts, "
                  "same audio, same seeds as the rows above. For these controllers the inflated-margin columns "
                  "are against the margin the filter enforced (the governed one).\n")
        md.append(beyond_summary(s1_1k, s2_1k))
        md.append("### Scenario 1\n")
        md.append(beyond([("N = 1000", s1_1k)]) + "\n")
        md.append(extra(s1_1k, PLUS) + "\n")
        md.append("### Scenario 2 (paper detector)\n")
        md.append(beyond([("N = 1000", s2_1k)]) + "\n")
        md.append(extra(s2_1k, PLUS) + "\n")
        if s2r_1k:
            md.append("### Scenario 2 (robust detector)\n")
            md.append(beyond([("N = 1000", s2r_1k)]) + "\n")
        for prefix, title in (("s1_plus", "Scenario 1"), ("s2_plus", "Scenario 2")):
            png = os.path.join("figures", f"{prefix}_trajectories.png")
            if os.path.exists(os.path.join(os.path.dirname(out_path), png)):
                md.append(f"{title}, the same trial with the beyond-paper controllers (`docs/{png}`, also `.svg`):"
                          f"\n\n![{title} beyond the paper]({png})\n")
    m1, m2 = load(work, "s1-mujoco-n1000.json"), load(work, "s2-mujoco-n1000.json")
    n1, n2 = load(work, "s1-mujoco-no-margin-n1000.json"), load(work, "s2-mujoco-no-margin-n1000.json")
    if m1 and m2:
        md.append("## On the MuJoCo robot with imperfect sensing and drive\n")
        md.append("`sim_host/scenarios/paper-s1-mujoco.toml` and `paper-s2-mujoco.toml`: the same scenarios, layouts "
                  "and seeds on a 30 kg differential-drive robot simulated by MuJoCo (docs/plant.md), with odometry "
                  "noise up to 2 cm / 1 deg / 0.05 m/s, odometry latency 0-50 ms and a drive lag of 0-150 ms drawn "
                  "per trial. The -plus controllers grow the robot by the robust margin their bounds give and "
                  "compensate the latency (docs/math.md, \"Robust margin\"); **no margin** is the same with "
                  "`[robust] enabled = false`. Contacts are what MuJoCo reports between the robot's footprint and "
                  "an obstacle or wall (obstacle radii are configuration-space radii, so a contact is the robot's "
                  "centre reaching a physical radius).\n")
        md.append("### Scenario 1\n")
        md.append(plant_table([("ideal", s1_1k), ("MuJoCo", m1), ("MuJoCo, no margin", n1)]) + "\n")
        md.append("### Scenario 2 (paper detector)\n")
        md.append(plant_table([("ideal", s2_1k), ("MuJoCo", m2), ("MuJoCo, no margin", n2)]) + "\n")
    md.append("## Figures\n")
    for prefix, title in (("s1", "Scenario 1"), ("s2", "Scenario 2")):
        for kind, what in (("trajectories", "trajectories at three time stamps"), ("h1", "h1 over time"),
                           ("detector", "detector cues")):
            png = os.path.join("figures", f"{prefix}_{kind}.png")
            if os.path.exists(os.path.join(os.path.dirname(out_path), png)):
                md.append(f"{title}, {what} (`docs/{png}`, also `.svg`):\n\n![{title} {what}]({png})\n")
    md.append("## Benchmark\n")
    md.append("```\n" + bench + "\n```\n")
    md.append("## Commands\n")
    md.append("```\n" + commands + "\n```\n")
    tmp = out_path + ".tmp"
    with open(tmp, "w") as f:
        f.write("\n".join(md))
    os.replace(tmp, out_path)


if __name__ == "__main__":
    main()
