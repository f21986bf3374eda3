#!/usr/bin/env python3
"""Report generator for cloudsky-bench results.

Usage: bench/report.py JSON [JSON ...] --out DIR [--flip]

Reads one or more cloudsky-bench JSON files (schema "cloudsky-bench/1"), optionally adds
the mean FLIP error between each row's test and reference images, and writes DIR/report.md
plus PNG plots (Pareto front, time against resolution, time against coverage scale).

Exit status: 0 on success, 1 when a needed Python package is missing, 2 on bad input.
"""

import argparse
import json
import re
import sys
from collections import defaultdict
from dataclasses import dataclass
from pathlib import Path

try:
    import numpy as np
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError as missing:
    sys.exit(f"report.py: {missing.name} is not installed (pip install -r bench/requirements.txt)")

SCHEMA = "cloudsky-bench/1"

# Scenarios left out of every mean: with no clouds their error is zero by construction and
# their time is the sky alone, which would flatten the differences between presets.
EXCLUDED_FROM_MEANS = {"empty_sky"}

# Fields every row must carry, as dotted paths into the row object.
REQUIRED_ROW_FIELDS = (
    "preset", "scenario", "width", "height", "device", "driver", "coverage_scale",
    "frames_timed", "gpu_ms_median", "gpu_ms_p95", "memory_gpu_bytes",
    "error.rel_rmse", "error.cloud_rel_rmse", "error.opacity_max",
)
NUMERIC_ROW_FIELDS = {
    "width", "height", "coverage_scale", "frames_timed", "gpu_ms_median", "gpu_ms_p95",
    "memory_gpu_bytes", "error.rel_rmse", "error.cloud_rel_rmse", "error.opacity_max",
}
REQUIRED_DOCUMENT_FIELDS = ("frames", "warmup", "rows")


class ReportError(Exception):
    """A problem that ends the run with a message and an exit status."""

    def __init__(self, message, status=2):
        super().__init__(message)
        self.status = status


@dataclass
class Entry:
    """One bench row together with where it came from."""

    row: dict
    source: Path
    index: int
    warmup: int
    complete: bool

    @property
    def resolution(self):
        """(width, height) of the row."""
        return (self.row["width"], self.row["height"])

    @property
    def label(self):
        """Short name of the row for messages."""
        return (f"{self.source}: row {self.index} (preset '{self.row.get('preset', '?')}', "
                f"scenario '{self.row.get('scenario', '?')}')")


# --------------------------------------------------------------------------- input


def field(obj, dotted):
    """Return obj's value at a dotted path such as 'error.rel_rmse', or raise KeyError."""
    for part in dotted.split("."):
        if not isinstance(obj, dict) or part not in obj:
            raise KeyError(dotted)
        obj = obj[part]
    return obj


def validate_row(entry):
    """Raise ReportError naming the row when a required field is missing or not a number."""
    if not isinstance(entry.row, dict):
        raise ReportError(f"{entry.source}: row {entry.index} is not a JSON object")
    for name in REQUIRED_ROW_FIELDS:
        try:
            value = field(entry.row, name)
        except KeyError:
            raise ReportError(f"{entry.label}: missing field '{name}'") from None
        if name in NUMERIC_ROW_FIELDS and (isinstance(value, bool) or not isinstance(value, (int, float))):
            raise ReportError(f"{entry.label}: field '{name}' is {value!r}, not a number")


def load_document(path):
    """Read and check one bench JSON file; return (document, list of Entry)."""
    try:
        with open(path, encoding="utf-8") as f:
            document = json.load(f)
    except OSError as e:
        raise ReportError(f"{path}: cannot read: {e.strerror}") from None
    except json.JSONDecodeError as e:
        raise ReportError(f"{path}: not valid JSON: {e}") from None
    schema = document.get("schema") if isinstance(document, dict) else None
    if schema != SCHEMA:
        raise ReportError(f"{path}: schema is {schema!r}, this report reads only '{SCHEMA}'")
    for name in REQUIRED_DOCUMENT_FIELDS:
        if name not in document:
            raise ReportError(f"{path}: missing top-level field '{name}'")
    if not isinstance(document["rows"], list):
        raise ReportError(f"{path}: 'rows' is not a list")
    complete = document.get("complete", True)
    if not complete:
        print(f"report.py: {path}: the run was interrupted (\"complete\": false); reporting its "
              f"{len(document['rows'])} rows", file=sys.stderr)
    entries = [Entry(row, path, i, document["warmup"], complete) for i, row in enumerate(document["rows"])]
    for entry in entries:
        validate_row(entry)
    return document, entries


def check_duplicates(entries):
    """Refuse two rows measuring the same thing (device, driver, size, scenario, coverage, preset)."""
    seen = {}
    for entry in entries:
        r = entry.row
        key = (r["device"], r["driver"], r["width"], r["height"], r["scenario"], r["coverage_scale"], r["preset"])
        if key in seen:
            raise ReportError(f"{entry.label} measures the same configuration as {seen[key].label}; "
                              "pass each measurement once")
        seen[key] = entry


# --------------------------------------------------------------------------- FLIP


def tone_map_srgb(linear):
    """Map linear HDR colour to sRGB-encoded LDR in [0, 1], as cloudsky-sim does for PNGs."""
    x = np.maximum(linear.astype(np.float64), 0.0)
    mapped = np.clip((x * (2.51 * x + 0.03)) / (x * (2.43 * x + 0.59) + 0.14), 0.0, 1.0)
    srgb = np.where(mapped <= 0.0031308, 12.92 * mapped, 1.055 * np.power(mapped, 1.0 / 2.4) - 0.055)
    return srgb.astype(np.float32)


def read_exr_rgb(openexr, path):
    """Return the final linear colour (channels R, G, B) of a bench EXR as an HxWx3 array."""
    try:
        with openexr.File(str(path)) as exr:
            channels = exr.channels()
            if "RGB" not in channels:
                raise ReportError(f"{path}: no R, G, B channels (found {sorted(channels)})")
            return np.array(channels["RGB"].pixels, dtype=np.float32)
    except (OSError, RuntimeError) as e:
        raise ReportError(f"{path}: cannot read EXR: {e}") from None


def resolve_image(entry, name):
    """Find the row's image file: as written, or relative to the JSON file's folder."""
    written = Path(entry.row["images"][name])
    for candidate in (written, entry.source.parent / written):
        if candidate.is_file():
            return candidate
    raise ReportError(f"{entry.label}: {name} image {written} not found")


def add_flip(entries):
    """Store error.flip_mean (LDR FLIP of the tone-mapped images) in every row with images."""
    try:
        import OpenEXR
        import flip_evaluator
    except ImportError as missing:
        raise ReportError(f"--flip needs the Python package '{missing.name}' "
                          "(pip install -r bench/requirements.txt)", status=1) from None
    with_images = [e for e in entries if "images" in e.row]
    if len(with_images) < len(entries):
        print(f"report.py: --flip: {len(entries) - len(with_images)} of {len(entries)} rows have no images "
              "and get no FLIP (run cloudsky-bench with --images DIR)", file=sys.stderr)
    for entry in with_images:
        test = tone_map_srgb(read_exr_rgb(OpenEXR, resolve_image(entry, "test")))
        reference = tone_map_srgb(read_exr_rgb(OpenEXR, resolve_image(entry, "reference")))
        if test.shape != reference.shape:
            raise ReportError(f"{entry.label}: test image is {test.shape}, reference {reference.shape}")
        _, mean, _ = flip_evaluator.evaluate(reference, test, "LDR", inputsRGB=True,
                                             applyMagma=False, computeMeanError=True)
        entry.row["error"]["flip_mean"] = float(mean)


def write_flip_json(documents, out_dir):
    """Write the FLIP-augmented documents: DIR/results_with_flip.json, one per input if several."""
    if len(documents) == 1:
        targets = [(documents[0][0], out_dir / "results_with_flip.json")]
    else:
        targets, used = [], set()
        for document, source in documents:
            name = f"results_with_flip_{source.stem}"
            while name in used:
                name += "_"
            used.add(name)
            targets.append((document, out_dir / f"{name}.json"))
    for document, target in targets:
        with open(target, "w", encoding="utf-8") as f:
            json.dump(document, f, indent=1)
            f.write("\n")
    return [t for _, t in targets]


# --------------------------------------------------------------------------- aggregation


def slug(text):
    """File-name friendly form of a device name."""
    return re.sub(r"[^a-z0-9]+", "-", text.lower()).strip("-") or "device"


def group_by(entries, key):
    """Group entries by key(entry), keeping first-seen order of groups and members."""
    groups = defaultdict(list)
    for entry in entries:
        groups[key(entry)].append(entry)
    return dict(groups)


def ordered_unique(values):
    """The distinct values in first-seen order."""
    return list(dict.fromkeys(values))


def averaged_entries(entries, series, cell):
    """Group entries by series(entry) and keep, in each group, only the cells that every group has.

    Rows of EXCLUDED_FROM_MEANS scenarios are left out unless nothing else is there. Returns
    ({series: [entries]}, number of cells dropped because some series lacked them)."""
    kept = [e for e in entries if e.row["scenario"] not in EXCLUDED_FROM_MEANS] or entries
    groups = group_by(kept, series)
    cell_sets = [{cell(e) for e in members} for members in groups.values()]
    common = set.intersection(*cell_sets) if cell_sets else set()
    dropped = len(set.union(*cell_sets) - common) if cell_sets else 0
    return {s: [e for e in members if cell(e) in common] for s, members in groups.items()}, dropped


def mean_field(entries, name):
    """Mean of a dotted row field over entries; None if any entry lacks it or there are none."""
    values = []
    for entry in entries:
        try:
            values.append(field(entry.row, name))
        except KeyError:
            return None
    return float(np.mean(values)) if values else None


def scenario_cell(entry):
    """The averaging cell of a row within one (device, resolution): scenario and coverage scale."""
    return (entry.row["scenario"], entry.row["coverage_scale"])


def preset_summary(entries):
    """Per-preset means over the common scenario cells, as {preset: {...}}, plus cells dropped."""
    groups, dropped = averaged_entries(entries, lambda e: e.row["preset"], scenario_cell)
    summary = {}
    for preset, members in groups.items():
        if not members:
            continue
        summary[preset] = {
            "cells": len(members),
            "scenarios": ordered_unique(e.row["scenario"] for e in members),
            "ms": mean_field(members, "gpu_ms_median"),
            "p95": mean_field(members, "gpu_ms_p95"),
            "rel_rmse": mean_field(members, "error.rel_rmse"),
            "cloud_rel_rmse": mean_field(members, "error.cloud_rel_rmse"),
            "opacity_max": mean_field(members, "error.opacity_max"),
            "flip_mean": mean_field(members, "error.flip_mean"),
        }
    return summary, dropped


def pareto(summary):
    """For each preset, the presets dominating it in (time, rel_rmse); an empty list means Pareto-optimal."""
    def dominates(a, b):
        return (a["ms"] <= b["ms"] and a["rel_rmse"] <= b["rel_rmse"]
                and (a["ms"] < b["ms"] or a["rel_rmse"] < b["rel_rmse"]))
    return {p: [q for q, sq in summary.items() if q != p and dominates(sq, sp)] for p, sp in summary.items()}


# --------------------------------------------------------------------------- Markdown


def fmt(value, spec):
    """Format a number, or an em dash when it is missing."""
    return "—" if value is None else format(value, spec)


def pct(value):
    """Format a fraction as a percentage."""
    return fmt(None if value is None else 100.0 * value, ".3f")


def markdown_table(header, rows):
    """A Markdown table from a header list and rows of cell strings."""
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join(" --- " for _ in header) + "|"]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(lines)


def device_header(device, driver, entries):
    """The line naming device, driver, frames, warm-up and the timing method."""
    frames = ", ".join(str(n) for n in sorted({e.row["frames_timed"] for e in entries}))
    warmup = ", ".join(str(n) for n in sorted({e.warmup for e in entries}))
    incomplete = sorted({str(e.source) for e in entries if not e.complete})
    note = f" Incomplete run (interrupted): {', '.join(incomplete)}." if incomplete else ""
    return (f"Device **{device}**, driver {driver}, warm-up frames: {warmup}; "
            f"timed with GPU timestamps, median and p95 over {frames} frames.{note}")


def results_section(entries):
    """The per-row table of one (device, resolution)."""
    has_flip = any("flip_mean" in e.row["error"] for e in entries)
    coverages = ordered_unique(e.row["coverage_scale"] for e in entries)
    header = ["scenario"] + (["coverage scale"] if len(coverages) > 1 else []) + [
        "preset", "GPU ms median", "p95", "rel RMSE (%)", "cloud rel RMSE (%)", "max opacity error"
    ] + (["FLIP mean"] if has_flip else []) + ["GPU memory (MiB)"]
    scenarios = ordered_unique(e.row["scenario"] for e in entries)
    presets = ordered_unique(e.row["preset"] for e in entries)
    ordered = sorted(entries, key=lambda e: (scenarios.index(e.row["scenario"]), e.row["coverage_scale"],
                                             presets.index(e.row["preset"])))
    rows = []
    for e in ordered:
        r, err = e.row, e.row["error"]
        rows.append([r["scenario"]] + ([fmt(r["coverage_scale"], "g")] if len(coverages) > 1 else []) + [
            r["preset"], fmt(r["gpu_ms_median"], ".4g"), fmt(r["gpu_ms_p95"], ".4g"), pct(err["rel_rmse"]),
            pct(err["cloud_rel_rmse"]), fmt(err["opacity_max"], ".3f")
        ] + ([fmt(err.get("flip_mean"), ".4f")] if has_flip else []) + [
            fmt(r["memory_gpu_bytes"] / 2**20, ".1f")])
    return markdown_table(header, rows)


def summary_section(summary, dropped, dominators):
    """The per-preset means and the Pareto set of one (device, resolution)."""
    if not summary:
        return "No scenario was measured with every preset; nothing to average."
    has_flip = any(s["flip_mean"] is not None for s in summary.values())
    header = ["preset", "rows averaged", "GPU ms median", "p95", "rel RMSE (%)", "cloud rel RMSE (%)",
              "max opacity error"] + (["FLIP mean"] if has_flip else []) + ["Pareto"]
    rows = [[p, str(s["cells"]), fmt(s["ms"], ".4g"), fmt(s["p95"], ".4g"), pct(s["rel_rmse"]),
             pct(s["cloud_rel_rmse"]), fmt(s["opacity_max"], ".3f")]
            + ([fmt(s["flip_mean"], ".4f")] if has_flip else []) + ["yes" if not dominators[p] else ""]
            for p, s in summary.items()]
    scenarios = ", ".join(ordered_unique(name for s in summary.values() for name in s["scenarios"]))
    excluded = ", ".join(sorted(EXCLUDED_FROM_MEANS))
    lines = [f"Means per preset over the scenarios {scenarios}, all coverage scales "
             f"({excluded} is averaged only when it is the only scenario):", "", markdown_table(header, rows), ""]
    if dropped:
        lines += [f"({dropped} scenario/coverage cells left out because not every preset has them.)", ""]
    front = [p for p, d in dominators.items() if not d]
    lines.append("Pareto set in (GPU ms median, rel RMSE): " + ", ".join(front) + ".")
    beaten = [(p, d) for p, d in dominators.items() if d]
    if beaten:
        lines += [""] + [f"- {p} is dominated by {', '.join(d)}" for p, d in beaten]
    return "\n".join(lines)


# --------------------------------------------------------------------------- plots


def drop_nonpositive(points, log_axes, what, title):
    """Keep points whose coordinates on the log axes (indices into each point) are > 0; warn about the rest."""
    kept = [p for p in points if all(p[i] > 0 for i in log_axes)]
    if len(kept) < len(points):
        print(f"report.py: {title}: {len(points) - len(kept)} {what} with a value <= 0 left off the log axes",
              file=sys.stderr)
    return kept


def save(fig, path):
    """Write a figure as PNG and close it."""
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def plot_pareto(summary, dominators, device, resolution, path):
    """GPU time (log) against rel RMSE, one labelled point per preset, the front as a line."""
    title = f"{device}, {resolution[0]}x{resolution[1]}"
    points = drop_nonpositive([(s["ms"], 100.0 * s["rel_rmse"], p) for p, s in summary.items()], (0,),
                              "presets", title)
    if not points:
        return False
    fig, ax = plt.subplots(figsize=(7, 5))
    ax.scatter([p[0] for p in points], [p[1] for p in points], color="tab:blue", zorder=3)
    for x, y, name in points:
        ax.annotate(name, (x, y), textcoords="offset points", xytext=(5, 4), fontsize=9)
    front = sorted((x, y) for x, y, name in points if not dominators[name])
    ax.plot([f[0] for f in front], [f[1] for f in front], color="tab:red", label="Pareto front", zorder=2)
    ax.set_xscale("log")
    ax.set_xlabel("GPU time, median (ms, mean over scenarios, log scale)")
    ax.set_ylabel("relative RMSE vs reference (%, mean over scenarios)")
    ax.set_title(f"Time vs error: {title}")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    save(fig, path)
    return True


def nominal_coverage(entries):
    """The coverage scale to hold fixed when another axis varies: 1 if measured, else the most common."""
    scales = [e.row["coverage_scale"] for e in entries]
    return 1.0 if 1.0 in scales else max(set(scales), key=scales.count)


def plot_lines(series, xlabel, title, path, log_x):
    """One line per preset from {preset: [(x, ms)]}; y is GPU time in ms on a log axis."""
    fig, ax = plt.subplots(figsize=(7, 5))
    drawn = 0
    for preset, points in series.items():
        points = sorted(drop_nonpositive(points, (0, 1) if log_x else (1,), "points", f"{title} / {preset}"))
        if points:
            ax.plot([p[0] for p in points], [p[1] for p in points], marker="o", label=preset)
            drawn += 1
    if not drawn:
        plt.close(fig)
        return False
    if log_x:
        ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel(xlabel)
    ax.set_ylabel("GPU time, median (ms, mean over scenarios, log scale)")
    ax.set_title(title)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    save(fig, path)
    return True


def plot_time_vs_resolution(entries, device, path):
    """Mean GPU time per preset against megapixels, log-log, at the nominal coverage scale."""
    coverage = nominal_coverage(entries)
    at_coverage = [e for e in entries if e.row["coverage_scale"] == coverage]
    groups, _ = averaged_entries(at_coverage, lambda e: (e.row["preset"], e.resolution), lambda e: e.row["scenario"])
    series = defaultdict(list)
    for (preset, (w, h)), members in groups.items():
        if members:
            series[preset].append((w * h / 1e6, mean_field(members, "gpu_ms_median")))
    return plot_lines(series, "image size (megapixels, log scale)",
                      f"Time vs resolution: {device} (coverage scale {coverage:g})", path, log_x=True)


def plot_time_vs_coverage(entries, device, path):
    """Mean GPU time per preset against coverage scale, at the largest resolution measured."""
    resolution = max({e.resolution for e in entries}, key=lambda r: (r[0] * r[1], r))
    at_resolution = [e for e in entries if e.resolution == resolution]
    groups, _ = averaged_entries(at_resolution, lambda e: (e.row["preset"], e.row["coverage_scale"]),
                                 lambda e: e.row["scenario"])
    series = defaultdict(list)
    for (preset, coverage), members in groups.items():
        if members:
            series[preset].append((coverage, mean_field(members, "gpu_ms_median")))
    return plot_lines(series, "coverage scale (multiplier of the scenario's coverage)",
                      f"Time vs coverage: {device} ({resolution[0]}x{resolution[1]})", path, log_x=False)


# --------------------------------------------------------------------------- main


def device_slugs(device_keys):
    """A file-name slug per (device, driver); the driver joins the slug only when a device has several."""
    drivers = defaultdict(set)
    for device, driver in device_keys:
        drivers[device].add(driver)
    return {(device, driver): slug(device if len(drivers[device]) == 1 else f"{device} {driver}")
            for device, driver in device_keys}


def write_report(entries, out_dir):
    """Write report.md and the plots; return the paths written."""
    written = []
    by_device = group_by(entries, lambda e: (e.row["device"], e.row["driver"]))
    slugs = device_slugs(by_device)
    lines = ["# cloudsky-bench report", ""]
    for (device, driver), device_entries in by_device.items():
        device_slug = slugs[(device, driver)]
        lines += [f"## {device}", "", device_header(device, driver, device_entries), ""]
        by_resolution = group_by(device_entries, lambda e: e.resolution)
        for (w, h), res_entries in sorted(by_resolution.items(), key=lambda kv: kv[0][0] * kv[0][1]):
            summary, dropped = preset_summary(res_entries)
            dominators = pareto(summary)
            lines += [f"### {w}x{h}", "", results_section(res_entries), "", "#### Per-preset summary", "",
                      summary_section(summary, dropped, dominators), ""]
            plot_path = out_dir / f"pareto_{device_slug}_{w}x{h}.png"
            if plot_pareto(summary, dominators, device, (w, h), plot_path):
                lines += [f"![Pareto front, {w}x{h}]({plot_path.name})", ""]
                written.append(plot_path)
        plot_path = out_dir / f"time_vs_resolution_{device_slug}.png"
        if plot_time_vs_resolution(device_entries, device, plot_path):
            lines += [f"![Time vs resolution]({plot_path.name})", ""]
            written.append(plot_path)
        if len({e.row["coverage_scale"] for e in device_entries}) > 1:
            plot_path = out_dir / f"time_vs_coverage_{device_slug}.png"
            if plot_time_vs_coverage(device_entries, device, plot_path):
                lines += [f"![Time vs coverage]({plot_path.name})", ""]
                written.append(plot_path)
    report = out_dir / "report.md"
    report.write_text("\n".join(lines), encoding="utf-8")
    return [report] + written


def parse_arguments(argv):
    """Command-line options."""
    parser = argparse.ArgumentParser(description="Markdown report and plots from cloudsky-bench JSON files.")
    parser.add_argument("json", nargs="+", type=Path, help="cloudsky-bench --json output (schema cloudsky-bench/1)")
    parser.add_argument("--out", required=True, type=Path, help="folder for report.md and the plots")
    parser.add_argument("--flip", action="store_true",
                        help="compute FLIP between test and reference images (rows need --images)")
    return parser.parse_args(argv)


def main(argv=None):
    """Run the report; return the exit status."""
    args = parse_arguments(argv)
    try:
        documents, entries = [], []
        for path in args.json:
            document, document_entries = load_document(path)
            documents.append((document, path))
            entries += document_entries
        if not entries:
            raise ReportError("no rows in " + ", ".join(str(p) for p in args.json))
        check_duplicates(entries)
        args.out.mkdir(parents=True, exist_ok=True)
        written = []
        if args.flip:
            add_flip(entries)
            written += write_flip_json(documents, args.out)
        written += write_report(entries, args.out)
    except ReportError as e:
        print(f"report.py: {e}", file=sys.stderr)
        return e.status
    for path in written:
        print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
