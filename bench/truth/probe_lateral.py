#!/usr/bin/env python3
"""Issue 28, part 3, a probe on cached renders only: does a lateral spread of the octaves'
light (the issue's "~40 m blur") hold on the truth set's scenes, fitted on the fitting half
and judged on the checking half?

  python3 bench/truth/probe_lateral.py DIR/truth_set.json [--sigmas 0,20,40,80,160]

The higher octaves' image is the reference with its octaves less the reference with one
(ref_sun - ref_single, both cached by truth_set.py --ss-spp). Two spreads over screen space,
with a Gaussian of `sigma` metres at the cloud (the pixel's footprint at the distance from
the camera to the cloud's centre, so only scenes seen from outside are used):
  blur   the higher octaves' radiance, normalised over the cloud's pixels;
  field  the higher octaves' radiance per unit of the pixel's opacity (the diffuse field the
         pixel's cloud scatters), smoothed the same way, times the pixel's opacity again.
The spread octaves are scaled by k (least squares on the fitting half's octaves term, all
scenes' pixels relative to their truth's norm), then scored on both halves: the octaves
alone against the sun-alone truth and the sum with our ambient against the full truth.
Not a library change: a screen-space filter would be a new GPU pass (docs/lighting.md).
"""
import argparse
import json
import math
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import truth as T  # noqa: E402
import truth_set as TS  # noqa: E402

CLOUD_CENTRE_Y = {"congestus": 4500.0}  # else the cumulus layer's ~2500 m


def outside_scene(name, scene):
    """Clusters seen from outside, at a distance (the footprint is defined there)."""
    return scene["weather"]["kind"] == "cluster" and "inside" not in name and "under" not in name


def spread(image, opacity, sigma_px, mode):
    if sigma_px <= 0:
        return image
    r = int(math.ceil(3 * sigma_px))
    ax = np.arange(-r, r + 1)
    g = np.exp(-0.5 * (ax / sigma_px) ** 2)
    cloud = (opacity >= TS.OPACITY_BINS[0]).astype(np.float64)

    def blur(x):  # separable Gaussian, zero outside the image
        pad = np.pad(x, [(r, r), (r, r)] + [(0, 0)] * (x.ndim - 2))
        tmp = sum(g[k] * pad[k:k + x.shape[0], :] for k in range(2 * r + 1))
        return sum(g[k] * tmp[:, k:k + x.shape[1]] for k in range(2 * r + 1))

    w = blur(cloud)
    if mode == "blur":
        out = blur(image * cloud[..., None]) / np.maximum(w, 1e-9)[..., None]
    else:
        field = image / np.maximum(opacity, 1e-3)[..., None] * cloud[..., None]
        out = blur(field) / np.maximum(w, 1e-9)[..., None] * opacity[..., None]
    return np.where(cloud[..., None] > 0, out, image)


def load(cache, name, scene, spp, width, height):
    tag = f"{name}_{width}x{height}"
    sun, opacity = TS.cloud_layer(os.path.join(cache, f"ref_sun_{tag}.exr"))
    full, _ = TS.cloud_layer(os.path.join(cache, f"ref_full_{tag}.exr"))
    single, _ = TS.cloud_layer(os.path.join(cache, f"ref_single_{tag}.exr"))
    return sun, full, single, opacity


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("run")
    ap.add_argument("--sigmas", default="0,20,40,80,160")
    ap.add_argument("--json", default="")
    args = ap.parse_args()
    with open(args.run) as f:
        report = json.load(f)
    cache = os.path.dirname(args.run)
    w, h = report["width"], report["height"]
    data = {}
    for name, e in report["scenes"].items():
        scene = TS.SCENES[name]
        if not outside_scene(name, scene):
            continue
        spp = e["mitsuba"]["spp"]
        ms = np.load(os.path.join(cache, f"mitsuba_ms_{name}_{w}x{h}_{spp}spp.npz"))
        sky = np.load(os.path.join(cache, f"mitsuba_skyonly_{name}_{w}x{h}_{spp}spp.npz"))
        scale = np.array(e["sun_at_layer_rgb"]) / T.BASE_SETTINGS["sun_intensity"]
        t_sun = 0.5 * (ms["a"] + ms["b"]) * scale
        t_sky = 0.5 * (sky["a"] + sky["b"])
        cam = np.array(scene["camera"])
        centre = np.array([TS.CENTRE[0], CLOUD_CENTRE_Y.get(name.split("_")[0], 2500.0), TS.CENTRE[1]])
        distance = float(np.linalg.norm(cam - centre))
        pixel_m = distance * 2 * math.tan(math.radians(scene["fov"]) / 2) / h
        data[name] = dict(e=e, t_sun=t_sun, t_full=t_sun + t_sky, pixel_m=pixel_m,
                          parts=load(cache, name, scene, spp, w, h))
    results = {}
    for mode in ("blur", "field"):
        for sigma in [float(s) for s in args.sigmas.split(",")]:
            spread_higher = {}
            for name, d in data.items():
                sun, full, single, opacity = d["parts"]
                spread_higher[name] = spread(sun - single, opacity, sigma / d["pixel_m"], mode)
            # k: least squares of sum over the fitting scenes of |single + k H - truth|^2 / |truth|^2.
            num = den = 0.0
            for name, d in data.items():
                if d["e"]["half"] != "fit":
                    continue
                single = d["parts"][2]
                norm = float((d["t_sun"] ** 2).sum())
                hh = spread_higher[name]
                num += float((hh * (d["t_sun"] - single)).sum()) / norm
                den += float((hh * hh).sum()) / norm
            k = num / den
            rows = {}
            for name, d in data.items():
                sun, full, single, opacity = d["parts"]
                octaves = single + k * spread_higher[name]
                total = full - sun + octaves
                noise = d["e"]["mitsuba"]["noise"]
                rows[name] = {"half": d["e"]["half"], "pixel_m": d["pixel_m"],
                              "octaves": TS.scores(octaves, d["t_sun"], noise["octaves"]),
                              "full": TS.scores(total, d["t_full"], noise["full"])}
            results[f"{mode}_{sigma:g}m"] = {"k": k, "scenes": rows}
            for half in ("check", "fit"):
                sel = [r for r in rows.values() if r["half"] == half]
                line = f"{mode:5s} sigma {sigma:5g} m k {k:.3f} {half:5s}:"
                for term in ("octaves", "full"):
                    worst = max(r[term]["rel_rmse_less_noise"] for r in sel)
                    mean = np.mean([r[term]["rel_rmse_less_noise"] for r in sel])
                    dev = max(abs(r[term]["mean_ratio"] - 1) for r in sel)
                    line += (f" {term} RMSE worst {100 * worst:.1f}% mean {100 * mean:.1f}%,"
                             f" worst mean dev {100 * dev:.1f}% |")
                print(line)
    if args.json:
        with open(args.json, "w") as f:
            json.dump(results, f, indent=1)


if __name__ == "__main__":
    main()
