#!/usr/bin/env python3
"""Runs a tiny cloudsky-bench and checks its JSON against the contract (CTest `bench_smoke`):
every row names preset, scenario, width, height, device, driver, gpu_ms_median, gpu_ms_p95,
passes and error (rel_rmse, opacity_max); values are finite and plausible."""
import json
import math
import subprocess
import sys
import tempfile
from pathlib import Path


def main():
    bench = sys.argv[1]
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "bench.json"
        # A variant with a second layer of its own coverage: empty_sky must be empty in it too.
        subprocess.run([bench, "--presets", "high,low", "--variant",
                        "low_two_layers=low,layer2_bottom_m=5000,layer2_top_m=6000,layer2_coverage=1",
                        "--resolutions", "32x18", "--scenarios",
                        "cumulus_ground,empty_sky", "--frames", "3", "--warmup", "1", "--warmup-ms", "0",
                        "--fetch-counts", "--validation", "--json", str(out)], check=True)
        doc = json.loads(out.read_text())
        # A flight file as a scenario (the shipped flight): one row, named after the file.
        flight_out = Path(tmp) / "flight.json"
        subprocess.run([bench, "--presets", "high", "--resolutions", "32x18", "--flight", "default", "--frames", "3",
                        "--warmup", "1", "--warmup-ms", "0", "--validation", "--json", str(flight_out)], check=True)
        flight_rows = json.loads(flight_out.read_text()).get("rows", [])
    problems = []
    if [r.get("scenario") for r in flight_rows] != ["flight:default"]:
        problems.append(f"--flight default: expected one row of scenario flight:default, got {flight_rows!r:.200}")
    elif not (flight_rows[0]["gpu_ms_median"] > 0 and math.isfinite(flight_rows[0]["error"]["rel_rmse"])):
        problems.append("--flight default: implausible time or error")
    if doc.get("schema") != "cloudsky-bench/1":
        problems.append(f"schema is {doc.get('schema')!r}")
    if not doc.get("complete"):
        problems.append("run not marked complete")
    rows = doc.get("rows", [])
    if len(rows) != 6:
        problems.append(f"expected 6 rows (2 presets and a variant x 2 scenarios), got {len(rows)}")
    for i, row in enumerate(rows):
        where = f"row {i} ({row.get('preset')}/{row.get('scenario')})"
        for key in ("preset", "scenario", "width", "height", "device", "driver", "gpu_ms_median", "gpu_ms_p95",
                    "passes", "error"):
            if key not in row:
                problems.append(f"{where}: missing {key}")
        if problems:
            continue
        if (row["width"], row["height"]) != (32, 18):
            problems.append(f"{where}: size {row['width']}x{row['height']}")
        if not (0 < row["gpu_ms_median"] <= row["gpu_ms_p95"] < 60000):
            problems.append(f"{where}: implausible times {row['gpu_ms_median']} / {row['gpu_ms_p95']}")
        if "clouds" not in row["passes"]:
            problems.append(f"{where}: no clouds pass timing")
        err = row["error"]
        for key in ("rel_rmse", "opacity_max"):
            if key not in err or not math.isfinite(err[key]) or err[key] < 0:
                problems.append(f"{where}: error.{key} = {err.get(key)}")
        if row["scenario"] == "empty_sky":
            # No cloud at all, no fetch; the sky itself is the sky-view LUT read through the
            # sampler's 8-bit filter weights (the reference reads it at double precision).
            if err["rel_rmse"] > 2e-3 or err["opacity_max"] != 0 or row["fetches_per_pixel"] != 0:
                problems.append(f"{where}: an empty sky must match its reference (within the sky LUT's filtering, "
                                f"2e-3: {err['rel_rmse']}), show no cloud and fetch nothing")
        elif row["fetches_per_pixel"] <= 0:
            problems.append(f"{where}: no texture fetches counted")
    for p in problems:
        print("check_bench_json:", p)
    print(f"check_bench_json: {len(rows)} rows, {'FAILED' if problems else 'ok'}")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
