#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""Regenerates the accuracy tables from mocap-eval on the BROAD trials, for a new dated page of docs/results/
(the latest: docs/results/2026-12-accuracy-broad.md). Stdlib only.

  tools/accuracy_tables.py --eval BIN --broad DIR --work DIR

Runs mocap-eval (plain runs and --sweep, always with --json) and prints markdown tables on stdout; progress goes
to stderr. Every sweep picks ONE parameter set for all trials at once by the mean total RMSE (never per trial).
Deterministic: fixed grids, and each fine grid is a fixed pattern around the coarse optimum.
tools/accuracy_tables.sh is the entry point.
"""

import argparse
import json
import math
import os
import subprocess
import sys
import time

# Quoted from the literature on these same 12 trials, NOT measured here (mean total / heading / inclination, deg).
QUOTED = [
    ("VQF 9D (quoted)", 2.195, 2.007, 0.737),
    ("Madgwick, beta=0.12 (quoted)", 4.564, None, None),
    ("Mahony (quoted)", 9.303, None, None),
]

# Coarse grids of the EKF sweeps. gyro_noise stays at its library default 0.01 rad/s: with R1 = k_a*|norm(a)-g| +
# accel_noise^2, scaling gyro_noise, accel_noise and mag_noise by c and k_a by c^2 leaves the gains unchanged (only
# the fixed initial_covariance transient differs), so sweeping the other three covers the noise ratios.
EKF_FIXED = {"gyro_noise": "0.01"}
EKF_COARSE = {
    "accel_noise": ["0.005", "0.01", "0.02", "0.05", "0.1"],
    "mag_noise": ["0.005", "0.01", "0.02", "0.05", "0.2"],
    "k_a": ["0", "0.0001", "0.001", "0.01"],
}
# Fine grid: factor FINE_STEP either side of the coarse optimum for accel_noise and mag_noise; k_a halves and
# doubles around a positive optimum and stays 0 when 0 won (table 4 sweeps k_a on its own).
FINE_STEP = math.sqrt(2.0)
MADGWICK_COARSE = ["0.005", "0.01", "0.02", "0.03", "0.05", "0.07", "0.1", "0.12", "0.15", "0.2", "0.3"]
MADGWICK_FINE_STEP = 1.2
# Table 4: the small k_a sweep, other parameters fixed.
# Reaches the paper's k_a = 1, because once R1 grows large the sign of the effect can flip.
KA_VALUES = ["0", "1e-06", "1e-05", "0.0001", "0.001", "0.003", "0.01", "0.03", "0.1", "0.3", "1"]
# Table 4 verdicts: differences below this (deg) count as no change.
DEAD_ZONE = 0.01

# Table 3: robust_two_stage_ekf with each addition switched off alone, then all off (= RobustTwoStageEkfParams::paper()).
ABLATIONS = [
    ("default", {}),
    ("init_time=0 (no start-up phase)", {"init_time": "0"}),
    ("exact_transition=false", {"exact_transition": "false"}),
    ("gyro_scale_noise=0 (no rate-proportional gyro error)", {"gyro_scale_noise": "0"}),
    ("bias estimation off (gyro_bias_noise=0, initial_bias_sigma=0)",
     {"gyro_bias_noise": "0", "initial_bias_sigma": "0"}),
    ("rest_detection=false", {"rest_detection": "false"}),
    ("accel_filter_tau=0 (raw accel)", {"accel_filter_tau": "0"}),
    ("rotation_compensation=false (readings at the stamp's orientation)", {"rotation_compensation": "false"}),
    ("mag_rejection=false", {"mag_rejection": "false"}),
    ("scalar_heading=false (paper's 3-vector stage 2)", {"scalar_heading": "false"}),
    ("decoupling=literal", {"decoupling": "literal"}),
    ("use_mag=false (6D: only inclination meaningful)", {"use_mag": "false"}),
    ("all off (= paper())", {"exact_transition": "false", "gyro_scale_noise": "0", "gyro_bias_noise": "0",
                             "initial_bias_sigma": "0", "init_time": "0", "accel_filter_tau": "0",
                             "rotation_compensation": "false", "accel_gate": "0", "rest_detection": "false",
                             "mag_rejection": "false", "scalar_heading": "false"}),
]

# The lag of BROAD's gyro behind its optical reference, as far as a sweep of gyro_delay over these trials finds it
# (docs/results/2026-12-accuracy-broad.md §6): a property of the recording, not of the filter, so never a
# default.
GYRO_DELAY = "0.0025"

KEYS = ("total_rmse_deg", "heading_rmse_deg", "inclination_rmse_deg")


def log(msg):
    print(msg, file=sys.stderr, flush=True)


class Runner:
    def __init__(self, binary, trials, work):
        self.binary = binary
        self.trials = trials
        self.work = work
        self.count = 0
        self.commands = []

    def run(self, filt, sets=None, sweeps=None, out=None):
        """One mocap-eval call; returns its JSON."""
        self.count += 1
        path = os.path.join(self.work, f"run{self.count:03d}.json")
        cmd = [self.binary, "--filter", filt]
        for k, v in (sets or {}).items():
            cmd += ["--set", f"{k}={v}"]
        for k, vs in (sweeps or {}).items():
            cmd += ["--sweep", f"{k}={','.join(vs)}"]
        if out:
            cmd += ["--out", out]
        cmd += ["--json", path] + self.trials
        t0 = time.monotonic()
        subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
        log(f"  {filt} {' '.join(cmd[3:-len(self.trials) - 2])}  ({time.monotonic() - t0:.1f} s)")
        with open(path) as f:
            return json.load(f)

    def sweep(self, filt, sets, grid):
        """Best combination of a sweep: (set dict, mean dict, per-trial dict, number of combinations)."""
        d = self.run(filt, sets=sets, sweeps=grid)
        combos = d["combinations"]
        best = min(combos, key=lambda c: c["mean"]["total_rmse_deg"])  # mocap-eval ranks too; be explicit
        return best["set"], best["mean"], best["trials"], len(combos)


def fmt(v, digits=3):
    return "–" if v is None else f"{v:.{digits}f}"


def fmt_delta(v):
    return f"{v:+.3f}"


def num(s):
    return f"{float(s):.3g}"


def around(value, step):
    v = float(value)
    return [num(v / step), num(v), num(v * step)]


def sweep_ekf(runner, filt, base):
    """Coarse-to-fine sweep of accel_noise, mag_noise, k_a with gyro_noise fixed; returns the best set."""
    sets = dict(base, **EKF_FIXED)
    coarse, _, _, n1 = runner.sweep(filt, sets, EKF_COARSE)
    fine_grid = {
        "accel_noise": around(coarse["accel_noise"], FINE_STEP),
        "mag_noise": around(coarse["mag_noise"], FINE_STEP),
        "k_a": ["0"] if float(coarse["k_a"]) == 0.0 else around(coarse["k_a"], 2.0),
    }
    fine, mean, trials, n2 = runner.sweep(filt, sets, fine_grid)
    best = dict(sets, **fine)
    return best, mean, trials, n1 + n2


def mean_of(trials, names, key):
    vals = [trials[n][key] for n in names]
    return sum(vals) / len(vals)


def set_str(s):
    return " ".join(f"{k}={v}" for k, v in s.items()) if s else "(defaults)"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--eval", required=True, help="mocap-eval binary")
    ap.add_argument("--broad", required=True, help="BROAD CSV directory (with trials.json)")
    ap.add_argument("--work", required=True, help="scratch directory")
    args = ap.parse_args()

    trial_files = sorted(os.path.join(args.broad, f) for f in os.listdir(args.broad) if f.endswith(".csv"))
    names = [os.path.splitext(os.path.basename(f))[0] for f in trial_files]
    with open(os.path.join(args.broad, "trials.json")) as f:
        meta = json.load(f)
    # BROAD's groups, restricted to the trials we have; groups without any of our trials are left out.
    groups = []
    for g in meta["groups"]:
        members = [n for n in names if g["name"] in meta["trials"][n]["groups"]]
        if members:
            groups.append((g["name"], members))
    r = Runner(args.eval, trial_files, args.work)
    t_start = time.monotonic()
    out = []
    p = out.append

    # ---- sweeps -------------------------------------------------------------------------------------------
    log("sweeps")
    ts_geo, ts_geo_mean, ts_geo_trials, n_geo = sweep_ekf(r, "two_stage_ekf", {"decoupling": "geometric"})
    ts_lit, ts_lit_mean, _, n_lit = sweep_ekf(r, "two_stage_ekf", {"decoupling": "literal"})
    se, se_mean, _, n_se = sweep_ekf(r, "single_ekf", {})
    mg_coarse, _, _, n_mg1 = r.sweep("madgwick", {}, {"beta": MADGWICK_COARSE})
    mg_fine, mg_mean, _, n_mg2 = r.sweep("madgwick", {},
                                         {"beta": around(mg_coarse["beta"], MADGWICK_FINE_STEP)})
    mg = dict(mg_fine)

    # ---- plain runs ---------------------------------------------------------------------------------------
    log("runs")
    robust = r.run("robust_two_stage_ekf")
    robust_lit = r.run("robust_two_stage_ekf", {"decoupling": "literal"})
    robust_delay = r.run("robust_two_stage_ekf", {"gyro_delay": GYRO_DELAY})
    ts_def = r.run("two_stage_ekf")
    ts_def_lit = r.run("two_stage_ekf", {"decoupling": "literal"})
    se_def = r.run("single_ekf")
    mg_012 = r.run("madgwick", {"beta": "0.12"})

    # ---- table 1 ------------------------------------------------------------------------------------------
    p("### 1. Mean over the 12 trials\n")
    p("RMSE in degrees, mean of the per-trial RMSEs. \"Sweep\" rows use ONE parameter set for all 12 trials, chosen "
      "by the mean total RMSE over the same 12 trials (so they are in-sample optima, not held-out figures).\n")
    p("| filter | parameters | total | heading | inclination |")
    p("|---|---|---:|---:|---:|")

    def row(label, params, mean):
        p(f"| {label} | {params} | {fmt(mean['total_rmse_deg'])} | {fmt(mean['heading_rmse_deg'])} "
          f"| {fmt(mean['inclination_rmse_deg'])} |")

    row("robust_two_stage_ekf, defaults (geometric)", "library defaults", robust["mean"])
    row("robust_two_stage_ekf, decoupling=literal", "defaults + decoupling=literal", robust_lit["mean"])
    row("robust_two_stage_ekf + BROAD's gyro lag (not a default, see §6)", f"defaults + `gyro_delay={GYRO_DELAY}`",
        robust_delay["mean"])
    row("two_stage_ekf, best sweep set, geometric", f"`{set_str(ts_geo)}`", ts_geo_mean)
    row("two_stage_ekf, best sweep set, literal", f"`{set_str(ts_lit)}`", ts_lit_mean)
    row("two_stage_ekf, library defaults, geometric", "library defaults", ts_def["mean"])
    row("two_stage_ekf, library defaults, literal", "defaults + decoupling=literal",
        ts_def_lit["mean"])
    row("single_ekf, best sweep set", f"`{set_str(se)}`", se_mean)
    row("single_ekf, library defaults", "library defaults", se_def["mean"])
    row("madgwick, beta=0.12", "`beta=0.12`", mg_012["mean"])
    row("madgwick, best sweep beta", f"`{set_str(mg)}`", mg_mean)
    for label, t, h, i in QUOTED:
        p(f"| {label} | published, not measured here | {fmt(t)} | {fmt(h)} | {fmt(i)} |")
    p("")
    p(f"Sweep sizes (combinations, coarse + fine): two_stage_ekf geometric {n_geo}, literal {n_lit}, single_ekf "
      f"{n_se}, madgwick {n_mg1 + n_mg2}. EKF grids: gyro_noise fixed at {EKF_FIXED['gyro_noise']} (only the noise "
      f"ratios matter, see tools/accuracy_tables.py), coarse accel_noise {{{', '.join(EKF_COARSE['accel_noise'])}}} "
      f"x mag_noise {{{', '.join(EKF_COARSE['mag_noise'])}}} x k_a {{{', '.join(EKF_COARSE['k_a'])}}}, then "
      f"x/÷{FINE_STEP:.3g} around the optimum (k_a x/÷2 if positive). Madgwick: beta "
      f"{{{', '.join(MADGWICK_COARSE)}}}, then x/÷{MADGWICK_FINE_STEP} around the optimum.\n")

    # ---- table 2 ------------------------------------------------------------------------------------------
    p("### 2. Per trial\n")
    p("Total / heading / inclination RMSE (deg). two_stage_ekf: the geometric best sweep set of table 1. VQF per "
      "trial: not available (only the quoted mean is known).\n")
    p("| trial | robust_two_stage_ekf defaults | two_stage_ekf best sweep set | VQF 9D |")
    p("|---|---:|---:|---:|")

    def tri(m):
        return " / ".join(fmt(m[k]) for k in KEYS)

    for n in names:
        p(f"| {n} | {tri(robust['trials'][n])} | {tri(ts_geo_trials[n])} | not available |")
    p(f"| **mean** | {tri(robust['mean'])} | {tri(ts_geo_mean)} | 2.195 / 2.007 / 0.737 (quoted) |")
    p("")

    # ---- table 3 ------------------------------------------------------------------------------------------
    log("ablation")
    p("### 3. Ablation of robust_two_stage_ekf\n")
    p("Each addition switched off alone (other parameters at their defaults), then all off. Delta = row minus "
      "default (positive = worse). With use_mag=false the heading is unobserved, so only the inclination is "
      "meaningful in that row.\n")
    p("| variant | total | heading | inclination | Δ total | Δ heading | Δ inclination |")
    p("|---|---:|---:|---:|---:|---:|---:|")
    base = robust["mean"]
    for label, sets in ABLATIONS:
        m = base if not sets else r.run("robust_two_stage_ekf", sets)["mean"]
        d = [m[k] - base[k] for k in KEYS]
        if sets.get("use_mag") == "false":
            p(f"| {label} | ({fmt(m[KEYS[0]])}) | ({fmt(m[KEYS[1]])}) | {fmt(m[KEYS[2]])} | – | – | "
              f"{fmt_delta(d[2])} |")
        else:
            p(f"| {label} | {fmt(m[KEYS[0]])} | {fmt(m[KEYS[1]])} | {fmt(m[KEYS[2]])} | {fmt_delta(d[0])} | "
              f"{fmt_delta(d[1])} | {fmt_delta(d[2])} |")
    # Reference: the plain filter at the robust filter's noise; "all off" is meant to be it up to details.
    noise = {k: robust["params"][k] for k in ("gyro_noise", "accel_noise", "k_a", "mag_noise")}
    m = r.run("two_stage_ekf", {k: repr(v) for k, v in noise.items()})["mean"]
    d = [m[k] - base[k] for k in KEYS]
    p(f"| reference: two_stage_ekf at the same noise (`{set_str({k: repr(v) for k, v in noise.items()})}`) "
      f"| {fmt(m[KEYS[0]])} | {fmt(m[KEYS[1]])} | {fmt(m[KEYS[2]])} | {fmt_delta(d[0])} | {fmt_delta(d[1])} "
      f"| {fmt_delta(d[2])} |")
    p("")

    # ---- table 4 ------------------------------------------------------------------------------------------
    log("k_a")
    p("### 4. Adaptive R1 (k_a > 0) vs fixed R1 (k_a = 0), per BROAD group\n")
    p(f"k_a swept over {{{', '.join(KA_VALUES)}}} with every other parameter fixed; \"best k_a > 0\" is the "
      "positive value with the lowest mean total RMSE over all 12 trials (one value for all trials). Cells: mean "
      "inclination / mean total RMSE (deg) over the group's trials; Δ = best k_a>0 minus k_a=0 (negative = "
      "adaptive R1 helps). Verdict: helps / hurts when no difference goes the other way by "
      f"{DEAD_ZONE}° or more and at least one does this way; no change when both are below {DEAD_ZONE}°.\n")
    p("Group membership (BROAD trials.json, restricted to our 12 trials): "
      + "; ".join(f"{g} ({len(m)}): {', '.join(x[:2] for x in m)}" for g, m in groups) + ".\n")
    summary = []
    for title, filt, sets in (
            ("two_stage_ekf at its best sweep set (geometric)", "two_stage_ekf",
             {k: v for k, v in ts_geo.items() if k != "k_a"}),
            ("robust_two_stage_ekf at its defaults", "robust_two_stage_ekf", {}),
            # Its default low-passes the accelerometer, which hides |norm(a)-g| from R1; raw accel is where
            # eq. 16 is meant to act.
            ("robust_two_stage_ekf, defaults but accel_filter_tau=0 (raw accel)", "robust_two_stage_ekf",
             {"accel_filter_tau": "0"})):
        d = r.run(filt, sets=sets, sweeps={"k_a": KA_VALUES})
        by_ka = {c["set"]["k_a"]: c for c in d["combinations"]}
        pos = [c for k, c in by_ka.items() if float(k) > 0]
        best = min(pos, key=lambda c: c["mean"]["total_rmse_deg"])
        zero = by_ka["0"]
        kb = best["set"]["k_a"]
        p(f"**{title}** (`{set_str(sets)}`): mean total over all 12 trials per k_a: "
          + ", ".join(f"{k}: {fmt(by_ka[k]['mean']['total_rmse_deg'])}" for k in KA_VALUES)
          + f". Best k_a > 0: **{kb}**.\n")
        p(f"| group (trials) | k_a=0 incl / total | k_a={kb} incl / total | Δ incl | Δ total | verdict |")
        p("|---|---:|---:|---:|---:|---|")
        helps, hurts = [], []
        for g, members in groups:
            i0, t0 = (mean_of(zero["trials"], members, k) for k in (KEYS[2], KEYS[0]))
            i1, t1 = (mean_of(best["trials"], members, k) for k in (KEYS[2], KEYS[0]))
            di, dt = i1 - i0, t1 - t0
            signs = {0 if abs(x) < DEAD_ZONE else (1 if x > 0 else -1) for x in (di, dt)}
            if signs == {0}:
                verdict = "no change"
            elif 1 not in signs:
                verdict = "helps"
            elif -1 not in signs:
                verdict = "hurts"
            else:
                verdict = "mixed"
            (helps if verdict == "helps" else hurts if verdict == "hurts" else []).append(g)
            p(f"| {g} ({len(members)}) | {fmt(i0)} / {fmt(t0)} | {fmt(i1)} / {fmt(t1)} | {fmt_delta(di)} | "
              f"{fmt_delta(dt)} | {verdict} |")
        p("")
        summary.append((title, kb, helps, hurts))
    for title, kb, helps, hurts in summary:
        p(f"- {title}, k_a={kb} vs 0: helps in "
          f"{', '.join(helps) if helps else 'no group'}; hurts in "
          f"{', '.join(hurts) if hurts else 'no group'}.")
    p("")

    # ---- table 5 ------------------------------------------------------------------------------------------
    log("metric check")
    est_dir = os.path.join(args.work, "estimates")
    os.makedirs(est_dir, exist_ok=True)
    ev = r.run("robust_two_stage_ekf", out=est_dir)
    py_json = os.path.join(args.work, "broad_metrics.json")
    here = os.path.dirname(os.path.abspath(__file__))
    subprocess.run([sys.executable, os.path.join(here, "broad_metrics.py"), args.broad, est_dir, "--json", py_json],
                   check=True, stdout=subprocess.DEVNULL)
    with open(py_json) as f:
        py = json.load(f)
    worst = (0.0, "", "")
    sample_mismatch = []
    for n in names:
        if py["trials"][n]["samples"] != ev["trials"][n]["samples"]:
            sample_mismatch.append(n)
        for k in KEYS:
            diff = abs(py["trials"][n][k] - ev["trials"][n][k])
            if diff >= worst[0]:
                worst = (diff, n, k)
    mean_diff = max(abs(py["mean"][k] - ev["mean"][k]) for k in KEYS)
    p("### 5. Metric cross-check\n")
    p("tools/broad_metrics.py (independent stdlib Python) on the `--out` estimates of robust_two_stage_ekf "
      "defaults, against mocap-eval's own figures for the same run:\n")
    p("| quantity | value |")
    p("|---|---|")
    p(f"| largest per-trial difference (36 figures) | {worst[0]:.2e} deg ({worst[1]}, {worst[2]}) |")
    p(f"| largest difference of the 3 means | {mean_diff:.2e} deg |")
    p(f"| trials whose sample counts differ | {', '.join(sample_mismatch) if sample_mismatch else 'none'} |")
    p("")
    p("(`--out` writes shortest round-trip doubles, so the estimates are exact; what remains is floating-point "
      "summation order.)\n" if worst[0] < 1e-6 else
      "**The two implementations disagree by more than 1e-6 deg: investigate.**\n")

    # ---- best sets ------------------------------------------------------------------------------------------
    p("### Best sweep sets (one set for all 12 trials)\n")
    p(f"- two_stage_ekf, geometric: `--filter two_stage_ekf {' '.join('--set ' + k + '=' + v for k, v in ts_geo.items())}`")
    p(f"- two_stage_ekf, literal: `--filter two_stage_ekf {' '.join('--set ' + k + '=' + v for k, v in ts_lit.items())}`")
    p(f"- single_ekf: `--filter single_ekf {' '.join('--set ' + k + '=' + v for k, v in se.items())}`")
    p(f"- madgwick: `--filter madgwick {' '.join('--set ' + k + '=' + v for k, v in mg.items())}`")
    p("")
    print("\n".join(out))
    log(f"done: {r.count} mocap-eval runs in {time.monotonic() - t_start:.0f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
