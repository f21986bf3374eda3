#!/usr/bin/env python3
"""How well the march's cost model predicts its measured GPU time (docs/cost-model.md).

    python3 bench/cost_fit.py BENCH.json [more.json ...] [--pass clouds] [--out FIT.json]

Reads cloudsky-bench rows that carry both a pass's GPU time and the cost model's figures
(`--cost-model`), and fits the time, per device, against each figure alone (least squares
with an intercept): the makespan scheduled at each occupancy (workgroups per
multiprocessor), the critical path, the warp-iterations and the lanes' total read rounds;
then against the best makespan together with the total rounds (the latency-bound tail and
the throughput-bound bulk). Prints r^2, slope (ms per read round) and intercept for each,
and writes them to --out. Rows without cost figures are skipped; exit status 2 when no row
has them.
"""
import argparse
import json
import sys

import numpy as np


def fit(xs, y):
    """Least squares y ~ X b + c: coefficients, intercept, r^2."""
    a = np.column_stack(list(xs) + [np.ones(len(y))])
    coef, *_ = np.linalg.lstsq(a, y, rcond=None)
    residual = y - a @ coef
    total = float(np.sum((y - y.mean()) ** 2))
    r2 = 1.0 - float(np.sum(residual**2)) / total if total > 0 else 0.0
    return [float(c) for c in coef[:-1]], float(coef[-1]), r2


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("inputs", nargs="+")
    parser.add_argument("--pass", dest="pass_name", default="clouds", help="the pass whose time is fitted")
    parser.add_argument("--out", help="write the fits as JSON here")
    args = parser.parse_args()

    by_device = {}
    for path in args.inputs:
        with open(path) as f:
            document = json.load(f)
        for row in document.get("rows", []):
            cost = row.get("cost_model")
            timing = row.get("passes", {}).get(args.pass_name)
            if not cost or not timing or cost.get("invocations", 0) == 0:
                continue
            by_device.setdefault(row["device"], []).append((row, cost, timing["median"]))
    if not by_device:
        print("cost_fit: no row has both cost figures and a '%s' time" % args.pass_name, file=sys.stderr)
        return 2

    report = {}
    for device, rows in by_device.items():
        y = np.array([t for _, _, t in rows])
        figures = {
            "critical_path": np.array([c["critical_path"] for _, c, _ in rows]),
            "warp_iterations": np.array([c["warp_iterations"] for _, c, _ in rows]),
            "lane_rounds": np.array([c["lane_rounds"] for _, c, _ in rows]),
        }
        for i, d in enumerate(rows[0][1]["devices"]):
            name = "makespan_g%d" % d["groups_per_multiprocessor"]
            figures[name] = np.array([c["devices"][i]["makespan"] for _, c, _ in rows])
        fits = {}
        print("%s: %d rows, %s time %.3f..%.3f ms" % (device, len(rows), args.pass_name, y.min(), y.max()))
        for name, x in figures.items():
            (slope,), intercept, r2 = fit([x], y)
            fits[name] = {"r2": r2, "slope_ms": slope, "intercept_ms": intercept}
            print("  %-18s r^2 %.3f  slope %.3g ms  intercept %.4f ms" % (name, r2, slope, intercept))
        best = max((n for n in figures if n.startswith("makespan")), key=lambda n: fits[n]["r2"])
        (a, b), intercept, r2 = fit([figures[best], figures["lane_rounds"]], y)
        fits["%s+lane_rounds" % best] = {"r2": r2, "slope_ms": [a, b], "intercept_ms": intercept}
        print("  %s + lane_rounds: r^2 %.3f  slopes %.3g, %.3g ms  intercept %.4f ms" % (best, r2, a, b, intercept))
        report[device] = {"rows": len(rows), "pass": args.pass_name, "fits": fits, "best_makespan": best}
    if args.out:
        with open(args.out, "w") as f:
            json.dump(report, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
