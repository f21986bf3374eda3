#!/usr/bin/env python3
"""Issue 28's tables and figures from a truth_set.py run.

  python3 bench/truth/truth_set_report.py DIR/truth_set.json --results bench/results/cpu/truth_set_DATE.json
      --markdown OUT.md --plot docs/truth_set_opacity_bins.png --pictures docs/truth_set_side_by_side.png
      --picture-scenes A,B,C --cache DIR

The results JSON is the run's, plus a summary: per half, per term, the worst and mean of
|mean ratio - 1| and of the relative RMSE with Mitsuba's noise removed, the number of
scenes within the issue's targets, and the opacity-binned ratio pooled over the half's
scenes (sums of ours and of the truth per bin, so large scenes weigh by their pixels).
"""
import argparse
import json
import os

import numpy as np

# The targets on the checking half: (|mean - 1|, relative RMSE less Mitsuba's noise).
TARGETS = {"octaves": (0.08, 0.20), "ambient": (0.08, 0.20), "full": (0.05, 0.15), "high": (None, 0.20)}
TERM_LABELS = {"octaves": "octaves (sun alone)", "ambient": "ambient (sky and ground alone)",
               "full": "reference, sun + sky", "high": "high (lavapipe)"}


def meets(term, sc):
    mean_bound, rmse_bound = TARGETS[term]
    ok = sc["rel_rmse_less_noise"] <= rmse_bound
    if mean_bound is not None:
        ok = ok and abs(sc["mean_ratio"] - 1.0) <= mean_bound
    return ok


def summary(report):
    out = {}
    for half in ("fit", "check"):
        scenes = {n: e for n, e in report["scenes"].items() if e["half"] == half}
        out[half] = {"scenes": sorted(scenes)}
        for term in TARGETS:
            rows = [e["terms"][term] for e in scenes.values() if term in e["terms"]]
            if not rows:
                continue
            dev = [abs(r["mean_ratio"] - 1.0) for r in rows]
            rmse = [r["rel_rmse_less_noise"] for r in rows]
            bins = []
            for k in range(len(rows[0]["opacity_bins"])):
                o = sum(r["opacity_bins"][k]["ours"] for r in rows)
                t = sum(r["opacity_bins"][k]["truth"] for r in rows)
                # The median of the scenes' own ratios (those with 10 pixels or more in the bin):
                # the pooled sums weigh a bright scene most.
                own = [r["opacity_bins"][k]["ratio"] for r in rows
                       if r["opacity_bins"][k]["pixels"] >= 10 and r["opacity_bins"][k]["ratio"] is not None]
                bins.append({"opacity": rows[0]["opacity_bins"][k]["opacity"],
                             "pixels": sum(r["opacity_bins"][k]["pixels"] for r in rows),
                             "ratio": o / t if t > 0 else None,
                             "median_of_scenes": float(np.median(own)) if own else None, "scenes": len(own)})
            out[half][term] = {"worst_mean_deviation": max(dev), "mean_mean_deviation": float(np.mean(dev)),
                               "worst_rel_rmse_less_noise": max(rmse), "mean_rel_rmse_less_noise": float(np.mean(rmse)),
                               "scenes_within_target": sum(meets(term, r) for r in rows), "scenes": len(rows),
                               "opacity_bins_pooled": bins}
    return out


def cell(term, sc):
    text = f"{sc['mean_ratio']:.3f} / {100 * sc['rel_rmse_less_noise']:.1f}%"
    return text if meets(term, sc) else f"**{text}**"


def markdown(report, summ):
    lines = []
    for half, title in (("check", "Checking half"), ("fit", "Fitting half")):
        lines += [f"#### {title}", "",
                  "| scene | opacity | octaves vs sun alone | ambient vs sky alone | reference vs full | "
                  "high vs full | single vs single scattering | Mitsuba noise (sun / sky / full) |",
                  "| --- | --- | --- | --- | --- | --- | --- | --- |"]
        for name in summ[half]["scenes"]:
            e = report["scenes"][name]
            t = e["terms"]
            ss = e.get("single_vs_ss")
            ss_text = f"{ss['mean_ratio']:.3f} / {100 * ss['rel_rmse']:.1f}%" if ss else "-"
            n = e["mitsuba"]["noise"]
            lines.append(f"| {name} | {e['mean_opacity']:.2f} | {cell('octaves', t['octaves'])} | "
                         f"{cell('ambient', t['ambient'])} | {cell('full', t['full'])} | "
                         f"{cell('high', t['high']) if 'high' in t else '-'} | {ss_text} | "
                         f"{100 * n['octaves']:.1f} / {100 * n['ambient']:.1f} / {100 * n['full']:.1f}% |")
        lines.append("")
    lines += ["#### Per half: worst (and mean) over the scenes, scenes within the issue's target", "",
              "| term | target (mean / RMSE) | checking: worst mean dev. | worst RMSE | within "
              "| fitting: worst mean dev. | worst RMSE | within |", "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    for term in TARGETS:
        mb, rb = TARGETS[term]
        row = f"| {TERM_LABELS[term]} | {'-' if mb is None else f'{100 * mb:.0f}%'} / {100 * rb:.0f}% |"
        for half in ("check", "fit"):
            s = summ[half].get(term)
            if not s:
                row += " - | - | - |"
                continue
            row += (f" {100 * s['worst_mean_deviation']:.1f}% ({100 * s['mean_mean_deviation']:.1f}%) |"
                    f" {100 * s['worst_rel_rmse_less_noise']:.1f}% ({100 * s['mean_rel_rmse_less_noise']:.1f}%) |"
                    f" {s['scenes_within_target']}/{s['scenes']} |")
        lines.append(row)
    lines += ["", "#### Opacity-binned ratio: ours / truth by the pixel's cloud opacity (ours), the median of "
              "the scenes' own ratios (in brackets: pooled sums over the half's scenes)", "",
              "| term | half | " + " | ".join(f"{b['opacity'][0]:.2f}-{b['opacity'][1]:.2f}"
                                            for b in summ["check"]["full"]["opacity_bins_pooled"]) + " |",
              "| --- | --- | " + " | ".join("---" for _ in summ["check"]["full"]["opacity_bins_pooled"]) + " |"]

    def fmt(b):
        med = "-" if b["median_of_scenes"] is None else f"{b['median_of_scenes']:.3f}"
        return med + ("" if b["ratio"] is None else f" ({b['ratio']:.3f})")
    for term in TARGETS:
        for half in ("check", "fit"):
            s = summ[half].get(term)
            if s:
                lines.append(f"| {TERM_LABELS[term]} | {half} | " + " | ".join(fmt(b) for b in s["opacity_bins_pooled"])
                             + " |")
    return "\n".join(lines) + "\n"


def plot(summ, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 2, figsize=(10, 4), sharey=True)
    for ax, half, title in ((axes[0], "check", "checking half"), (axes[1], "fit", "fitting half")):
        for term, style in (("octaves", "o-"), ("ambient", "s-"), ("full", "^-"), ("high", "v--")):
            s = summ[half].get(term)
            if not s:
                continue
            bins = s["opacity_bins_pooled"]
            x = [0.5 * (b["opacity"][0] + b["opacity"][1]) for b in bins]
            y = [b["median_of_scenes"] if b["median_of_scenes"] is not None else np.nan for b in bins]
            ax.plot(x, y, style, label=TERM_LABELS[term])
        ax.axhline(1.0, color="k", lw=0.8)
        ax.set_title(f"ours / Mitsuba by cloud opacity, {title}", fontsize=10)
        ax.set_xlabel("cloud opacity of the pixel (ours)")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("radiance ratio (median of the scenes')")
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=100)


def to_pixels(img, exposure):
    """A linear radiance image as 8-bit sRGB at `exposure`."""
    x = np.clip(img * exposure, 0, None)
    srgb = np.where(x <= 0.0031308, 12.92 * x, 1.055 * np.power(np.clip(x, 0.0031308, None), 1 / 2.4) - 0.055)
    return (np.clip(srgb, 0, 1) * 255 + 0.5).astype(np.uint8)


def mitsuba_terms(report, cache, name):
    """Mitsuba's sun-alone and sky-alone images of a scene, in the library's units."""
    e = report["scenes"][name]
    tag = f"{name}_{report['width']}x{report['height']}"
    spp = e["mitsuba"]["spp"]
    ms = np.load(os.path.join(cache, f"mitsuba_ms_{tag}_{spp}spp.npz"))
    sky = np.load(os.path.join(cache, f"mitsuba_skyonly_{tag}_{spp}spp.npz"))
    scale_rgb = np.array(e["sun_at_layer_rgb"]) / 20.0
    return 0.5 * (ms["a"] + ms["b"]) * scale_rgb, 0.5 * (sky["a"] + sky["b"])


def grid(rows, path, scale=3, label_h=14):
    """A PNG of rows of (label, [(image, exposure, caption)...]) cells."""
    from PIL import Image, ImageDraw
    cell_h, cell_w = (dim * scale for dim in rows[0][1][0][0].shape[:2])
    image = Image.new("RGB", (cell_w * max(len(r[1]) for r in rows), len(rows) * (cell_h + label_h)), (10, 10, 10))
    draw = ImageDraw.Draw(image)
    for r, (label, cells) in enumerate(rows):
        y = r * (cell_h + label_h)
        for i, (img, exposure, caption) in enumerate(cells):
            px = Image.fromarray(to_pixels(img, exposure)).resize((cell_w, cell_h), Image.NEAREST)
            image.paste(px, (i * cell_w, y + label_h))
            draw.text((i * cell_w + 3, y + 1), f"{label} {caption}" if i == 0 else caption, fill=(230, 230, 230))
    image.save(path)


def pictures(report, cache, names, path):
    """Rows of scenes: ours (octaves | ambient | full | high) above Mitsuba's (the same terms)."""
    import truth_set as TS
    cols = {"ours": ["octaves", "ambient", "reference", "high (lavapipe)"],
            "Mitsuba": ["sun alone", "sky + ground alone", "sun + sky + ground", "sun + sky + ground"]}
    rows = []
    for name in names:
        tag = f"{name}_{report['width']}x{report['height']}"
        sun, _ = TS.cloud_layer(os.path.join(cache, f"ref_sun_{tag}.exr"))
        full, _ = TS.cloud_layer(os.path.join(cache, f"ref_full_{tag}.exr"))
        high, _ = TS.cloud_layer(os.path.join(cache, f"gpu_high_{tag}.exr"))
        t_sun, t_sky = mitsuba_terms(report, cache, name)
        exposure = 0.8 / max(float(np.percentile(t_sun + t_sky, 99.5)), 1e-6)  # one a scene, from the truth
        for label, picture in (("ours", [sun, full - sun, full, high]),
                               ("Mitsuba", [t_sun, t_sky, t_sun + t_sky, t_sun + t_sky])):
            rows.append((name, [(img, exposure, f"{label}: {cols[label][i]}") for i, img in enumerate(picture)]))
    grid(rows, path)


def high_pictures(report, cache, names, labels, path):
    """A row a scene: Mitsuba's full truth, then `high` of each of truth_set.py's --preset-label
    `labels` (label, caption, run: the cached renders gpu_high_LABEL_SCENE, an empty label the
    unlabelled one), captioned with the mean ratio and RMSE from that run's JSON."""
    import truth_set as TS
    rows = []
    for name in names:
        tag = f"{name}_{report['width']}x{report['height']}"
        t_sun, t_sky = mitsuba_terms(report, cache, name)
        truth = t_sun + t_sky
        exposure = 0.8 / max(float(np.percentile(truth, 99.5)), 1e-6)
        cells = [(truth, exposure, "Mitsuba")]
        for label, caption, run in labels:
            img, _ = TS.cloud_layer(os.path.join(cache, f"gpu_high_{label + '_' if label else ''}{tag}.exr"))
            sc = run["scenes"][name]["terms"]["high"]
            cells.append((img, exposure, f"{caption}: {sc['mean_ratio']:.2f} / {100 * sc['rel_rmse_less_noise']:.0f}%"))
        rows.append((name, cells))
    grid(rows, path)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("run", help="truth_set.json of a truth_set.py run")
    ap.add_argument("--results", default="", help="write the run and its summary here")
    ap.add_argument("--markdown", default="", help="write the tables here")
    ap.add_argument("--plot", default="", help="opacity-binned ratio plot (PNG)")
    ap.add_argument("--pictures", default="", help="side-by-side PNG of --picture-scenes")
    ap.add_argument("--picture-scenes", default="")
    ap.add_argument("--cache", default="", help="the run's directory (for --pictures)")
    ap.add_argument("--high-pictures", default="",
                    help="PNG of --picture-scenes: Mitsuba's full truth beside `high` of each --high-runs")
    ap.add_argument("--high-runs", default="",
                    help="LABEL[:CAPTION]=RUN.json,...: truth_set.py --preset high runs and their --preset-label")
    args = ap.parse_args()
    with open(args.run) as f:
        report = json.load(f)
    report["summary"] = summary(report)
    if args.results:
        with open(args.results, "w") as f:
            json.dump(report, f, indent=1)
    md = markdown(report, report["summary"])
    if args.markdown:
        with open(args.markdown, "w") as f:
            f.write(md)
    else:
        print(md)
    if args.plot:
        plot(report["summary"], args.plot)
    if args.pictures:
        pictures(report, args.cache or os.path.dirname(args.run), args.picture_scenes.split(","), args.pictures)
    if args.high_pictures:
        labels = []
        for item in args.high_runs.split(","):
            label, run = item.split("=", 1)
            label, _, caption = label.partition(":")
            with open(run) as f:
                labels.append((label, caption or label or "high", json.load(f)))
        high_pictures(report, args.cache or os.path.dirname(args.run), args.picture_scenes.split(","), labels,
                      args.high_pictures)


if __name__ == "__main__":
    main()
