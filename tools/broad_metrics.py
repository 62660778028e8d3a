#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""BROAD orientation error metrics, written independently of the C++ library to cross-check mocap-eval.

Reads a trial CSV with ground truth (t,gyr_*,acc_*,mag_*,opt_qw,opt_qx,opt_qy,opt_qz,movement) and an
estimate CSV (t,qw,qx,qy,qz, one row per trial row, as `mocap-eval --out` writes) and prints the RMSE in
degrees of the total, heading and inclination error over the rows with movement == 1 and finite truth
(definitions: ../shared/data/broad/README.md, upstream broad_utils.calculateRMSE). Python stdlib only.

  tools/broad_metrics.py TRUTH_DIR OUT_DIR [--json FILE]    every OUT_DIR/*.csv against TRUTH_DIR/<same name>
  tools/broad_metrics.py TRUTH.csv ESTIMATE.csv [--json FILE]
"""

import argparse
import csv
import json
import math
import os
import sys

TRUTH_COLUMNS = ("opt_qw", "opt_qx", "opt_qy", "opt_qz", "movement")
ESTIMATE_COLUMNS = ("t", "qw", "qx", "qy", "qz")


class InputError(Exception):
    pass


def normalised(q):
    n = math.sqrt(sum(c * c for c in q))
    return tuple(c / n for c in q)


def hamilton(p, q):
    pw, px, py, pz = p
    qw, qx, qy, qz = q
    return (pw * qw - px * qx - py * qy - pz * qz,
            pw * qx + px * qw + py * qz - pz * qy,
            pw * qy - px * qz + py * qw + pz * qx,
            pw * qz + px * qy - py * qx + pz * qw)


def errors(q_imu, q_opt):
    """(total, heading, inclination) in radians of q_e = q_imu * conj(q_opt), in the earth frame."""
    w_o, x_o, y_o, z_o = normalised(q_opt)
    w, _, _, z = normalised(hamilton(normalised(q_imu), (w_o, -x_o, -y_o, -z_o)))
    total = 2.0 * math.acos(min(max(abs(w), 0.0), 1.0))
    heading = 2.0 * math.atan(abs(z / w)) if w != 0.0 else math.pi
    inclination = 2.0 * math.acos(min(max(math.sqrt(w * w + z * z), 0.0), 1.0))
    return total, heading, inclination


def read_columns(path, names):
    with open(path, newline="") as f:
        reader = csv.reader(f)
        try:
            header = next(reader)
        except StopIteration:
            raise InputError(f"{path}: empty file")
        missing = [n for n in names if n not in header]
        if missing:
            raise InputError(f"{path}: missing columns {', '.join(missing)}")
        index = [header.index(n) for n in names]
        rows = []
        for line_no, fields in enumerate(reader, start=2):
            if not fields:
                continue
            try:
                rows.append(tuple(float(fields[i]) for i in index))
            except (ValueError, IndexError):
                raise InputError(f"{path}:{line_no}: bad row")
        return rows


def rmse_of_pair(truth_path, estimate_path):
    truth = read_columns(truth_path, ("t",) + TRUTH_COLUMNS)
    estimate = read_columns(estimate_path, ESTIMATE_COLUMNS)
    if len(truth) != len(estimate):
        raise InputError(f"{estimate_path}: {len(estimate)} rows, but {truth_path} has {len(truth)}")
    sums = [0.0, 0.0, 0.0]
    n = 0
    for line_no, (tr, est) in enumerate(zip(truth, estimate), start=2):
        if tr[0] != est[0]:
            raise InputError(f"{estimate_path}:{line_no}: t={est[0]} but the trial has t={tr[0]}")
        q_opt = tr[1:5]
        if tr[5] != 1.0 or any(math.isnan(c) for c in q_opt):
            continue
        for k, e in enumerate(errors(est[1:5], q_opt)):
            sums[k] += e * e
        n += 1
    if n == 0:
        return {"total_rmse_deg": None, "heading_rmse_deg": None, "inclination_rmse_deg": None, "samples": 0}
    total, heading, inclination = (math.degrees(math.sqrt(s / n)) for s in sums)
    return {"total_rmse_deg": total, "heading_rmse_deg": heading, "inclination_rmse_deg": inclination,
            "samples": n}


def pairs(truth, out):
    if os.path.isdir(truth) != os.path.isdir(out):
        raise InputError("give two directories or two files")
    if not os.path.isdir(out):
        return [(truth, out)]
    names = sorted(n for n in os.listdir(out) if n.endswith(".csv"))
    if not names:
        raise InputError(f"{out}: no .csv files")
    return [(os.path.join(truth, n), os.path.join(out, n)) for n in names]


def fmt(v):
    return "n/a" if v is None else f"{v:.3f}"


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("truth", help="trial CSV with ground truth, or a directory of them")
    parser.add_argument("out", help="estimate CSV (t,qw,qx,qy,qz), or a directory of them")
    parser.add_argument("--json", metavar="FILE", help="also write the metrics as JSON")
    args = parser.parse_args()
    try:
        trials = {os.path.splitext(os.path.basename(t))[0]: rmse_of_pair(t, e)
                  for t, e in pairs(args.truth, args.out)}
    except (InputError, OSError) as e:
        print(f"broad_metrics.py: {e}", file=sys.stderr)
        return 1
    keys = ("total_rmse_deg", "heading_rmse_deg", "inclination_rmse_deg")
    valid = [m for m in trials.values() if m["samples"] > 0]
    mean = {k: (sum(m[k] for m in valid) / len(valid) if valid else None) for k in keys}
    mean["samples"] = sum(m["samples"] for m in valid)
    mean_label = f"mean of {len(valid)} trials"
    width = max(len(n) for n in list(trials) + [mean_label])
    print(f"{'trial':<{width}} {'samples':>9} " + " ".join(f"{k.split('_')[0]:>11}" for k in keys)
          + "   (RMSE, deg)")
    for name, m in list(trials.items()) + [(mean_label, mean)]:
        print(f"{name:<{width}} {m['samples']:>9} " + " ".join(f"{fmt(m[k]):>11}" for k in keys))
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"trials": trials, "mean": mean}, f, indent=2)
            f.write("\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
