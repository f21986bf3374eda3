#!/usr/bin/env python3
"""Issue 28's truth set: many scenes, each lighting term against its own path-traced truth.

  python3 bench/truth/truth_set.py --sim build/sample_sim/cloudsky-sim \\
      --sky-tool build/bench/cloudsky-sky-environment --out DIR [--scenes A,B] [--spp N] [--ss-spp N]
  python3 bench/truth/truth_set.py ... --report JSON [--markdown MD] [--plot PNG] [--pictures DIR]

Per scene (SCENES: clusters of several sizes, decks, a congestus, wisps; suns high to below
5 degrees from the side, behind and ahead; cameras outside, under the base and inside), with
truth.py's world (an export box that holds every cloud of the weather map, Mitsuba's volpath
on the exported density, our reference at 2x2 the size box-filtered):

  octaves  ours with ambient 0 (the sun's light alone)   Mitsuba: the sun alone, every bounce
  ambient  ours (ambient 1) - ours (ambient 0)            Mitsuba: the sky and ground alone
  full     ours with ambient 1                            Mitsuba: their sum (light transport
                                                          is linear in the emitters)
  high     the `high` preset on the GPU (cloudsky-sim
           --headless: lavapipe on a CPU machine)         the full truth

The ambient is the difference of two renders because the library has no setting that turns
the sun's term off alone (sun_intensity also scales the sky). The reference is deterministic
and its image linear in each term, so the difference is the ambient term exactly.

Every Mitsuba image is the mean of two independent halves; half their difference gives the
noise left in the mean, removed from each error in quadrature (truth.corrected). Renders are
cached in DIR (rerunning scores what is there).
"""
import argparse
import json
import math
import os
import subprocess
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import truth as T  # noqa: E402  (the shared world, Mitsuba scene and scoring)

CENTRE = T.CLUSTER_XZ  # every scene's cloud is centred there: (0, -3000)
LAYER_BOTTOM = 1500.0


def cluster(coverage, radius, cloud_type=1.0):
    return dict(kind="cluster", coverage=coverage, radius=radius, type=cloud_type)


def deck(coverage, half_size, cloud_type):
    return dict(kind="deck", coverage=coverage, half_size=half_size, type=cloud_type)


# half: "fit" (a model change may be tuned on these) or "check" (it is judged on these).
# camera (x, y, z) m; yaw 0 looks toward -Z (the cloud); sun azimuth from -Z toward +X:
# 0 ahead (toward), 90 to the side, 180 behind the camera. Each scene's optional keys:
# layer_top (m, default 4000), voxel (m, default 10), light_distance (m, default 6000; long
# enough to cross the box, as Mitsuba's shadow rays do), spp (Mitsuba's samples per pixel
# instead of --spp: the overcast deck's and the congestus's long random walks cost 5-10x a
# cumulus's, so they take fewer; their noise is reported beside each error and removed from
# it), ss (False: no single-scattering check, to save time on two deck views).
SCENES = {
    "cu900_side30": dict(half="fit", weather=cluster(0.8, 900.0), camera=(0.0, 2200.0, 1500.0), yaw=0.0, pitch=2.0,
                         fov=34.0, sun_azimuth=90.0, sun_elevation=30.0),
    "cu900_behind60": dict(half="check", weather=cluster(0.8, 900.0), camera=(0.0, 2200.0, 1500.0), yaw=0.0,
                           pitch=2.0, fov=34.0, sun_azimuth=180.0, sun_elevation=60.0),
    "cu500_toward12": dict(half="fit", weather=cluster(0.8, 500.0), camera=(0.0, 2300.0, -500.0), yaw=0.0,
                           pitch=4.0, fov=34.0, sun_azimuth=0.0, sun_elevation=12.0),
    "cu500_side4": dict(half="check", weather=cluster(0.8, 500.0), camera=(0.0, 2300.0, -500.0), yaw=0.0,
                        pitch=4.0, fov=34.0, sun_azimuth=90.0, sun_elevation=4.0, light_distance=12000.0),
    "cu1800_behind30": dict(half="check", weather=cluster(0.8, 1800.0), camera=(0.0, 2400.0, 4500.0), yaw=0.0,
                            pitch=3.0, fov=40.0, sun_azimuth=180.0, sun_elevation=30.0, voxel=20.0),
    "cu1800_side12": dict(half="fit", weather=cluster(0.8, 1800.0), camera=(0.0, 2400.0, 4500.0), yaw=0.0,
                          pitch=3.0, fov=40.0, sun_azimuth=90.0, sun_elevation=12.0, voxel=20.0,
                          light_distance=10000.0),
    "cu900_inside30": dict(half="check", weather=cluster(0.8, 900.0), camera=(0.0, 2400.0, -3000.0), yaw=20.0,
                           pitch=0.0, fov=60.0, sun_azimuth=90.0, sun_elevation=30.0),
    "cu900_under60": dict(half="fit", weather=cluster(0.8, 900.0), camera=(0.0, 900.0, -1500.0), yaw=0.0,
                          pitch=35.0, fov=50.0, sun_azimuth=180.0, sun_elevation=60.0),
    "sc_under30": dict(half="fit", weather=deck(0.68, 2500.0, 0.5), camera=(0.0, 1000.0, -3000.0), yaw=0.0,
                       pitch=40.0, fov=50.0, sun_azimuth=90.0, sun_elevation=30.0, voxel=15.0),
    "sc_above_toward12": dict(half="check", weather=deck(0.68, 2500.0, 0.5), camera=(0.0, 3600.0, 1500.0),
                              yaw=0.0, pitch=-14.0, fov=34.0, sun_azimuth=0.0, sun_elevation=12.0, voxel=15.0,
                              light_distance=10000.0),
    "st_under60": dict(half="check", weather=deck(1.0, 2500.0, 0.0), camera=(0.0, 1000.0, -3000.0), yaw=0.0,
                       pitch=40.0, fov=50.0, sun_azimuth=90.0, sun_elevation=60.0, spp=2048, ss=False),
    "st_inside30": dict(half="fit", weather=deck(1.0, 2500.0, 0.0), camera=(0.0, 1760.0, -3000.0), yaw=0.0,
                        pitch=0.0, fov=50.0, sun_azimuth=180.0, sun_elevation=30.0, spp=2048),
    "st_above_behind4": dict(half="fit", weather=deck(1.0, 2500.0, 0.0), camera=(0.0, 2700.0, -500.0), yaw=0.0,
                             pitch=-30.0, fov=40.0, sun_azimuth=180.0, sun_elevation=4.0, light_distance=12000.0,
                             spp=2048, ss=False),
    "st_above_side12": dict(half="check", weather=deck(1.0, 2500.0, 0.0), camera=(0.0, 2700.0, -500.0), yaw=0.0,
                            pitch=-30.0, fov=40.0, sun_azimuth=90.0, sun_elevation=12.0, light_distance=10000.0,
                            spp=2048),
    "congestus_side30": dict(half="check", weather=cluster(0.9, 1200.0), camera=(0.0, 3500.0, 6000.0), yaw=0.0,
                             pitch=12.0, fov=40.0, sun_azimuth=90.0, sun_elevation=30.0, layer_top=7500.0,
                             voxel=20.0, spp=4096),
    "congestus_toward12": dict(half="fit", weather=cluster(0.9, 1200.0), camera=(0.0, 3500.0, 6000.0), yaw=0.0,
                               pitch=12.0, fov=40.0, sun_azimuth=0.0, sun_elevation=12.0, layer_top=7500.0,
                               voxel=20.0, light_distance=10000.0, spp=4096),
    "wisps_side30": dict(half="fit", weather=cluster(0.6, 1200.0), camera=(0.0, 2200.0, 1500.0), yaw=0.0,
                         pitch=2.0, fov=40.0, sun_azimuth=90.0, sun_elevation=30.0),
    "wisps_toward3": dict(half="check", weather=cluster(0.6, 1200.0), camera=(0.0, 2200.0, 1500.0), yaw=0.0,
                          pitch=2.0, fov=40.0, sun_azimuth=0.0, sun_elevation=3.0, light_distance=12000.0),
}
BOX_MARGIN = 300.0  # metres around the weather's cloud (its bilinear texels reach past the shape)
OPACITY_BINS = [0.02, 0.2, 0.4, 0.6, 0.8, 1.0001]  # the pixel's cloud opacity (ours, box-filtered)


def layer_top(scene):
    return scene.get("layer_top", 4000.0)


def scene_settings(scene, **extra):
    settings = dict(T.BASE_SETTINGS, light_distance_m=scene.get("light_distance", 6000.0))
    if "layer_top" in scene:
        settings["layer_top_m"] = scene["layer_top"]
    settings.update(extra)
    return settings


def weather_tag(w):
    if w["kind"] == "cluster":
        return f"cl_c{w['coverage']:g}_r{w['radius']:g}_t{w['type']:g}".replace(".", "p")
    return f"deck_c{w['coverage']:g}_h{w['half_size']:g}_t{w['type']:g}".replace(".", "p")


def weather_image(w):
    """R coverage, B type on truth.py's map (512^2 over 65536 m): a disc of cloud (coverage
    falling as 1 - d^2 to the radius) or a square deck (flat coverage, a smooth 300 m edge)
    at CENTRE, zero elsewhere, so that the export box holds every cloud there is."""
    cell = T.WORLD_PERIOD / T.MAP_SIZE
    c = (np.arange(T.MAP_SIZE) + 0.5) * cell
    dx = (c[None, :] - CENTRE[0] + T.WORLD_PERIOD / 2) % T.WORLD_PERIOD - T.WORLD_PERIOD / 2
    dz = (c[:, None] - CENTRE[1] + T.WORLD_PERIOD / 2) % T.WORLD_PERIOD - T.WORLD_PERIOD / 2
    if w["kind"] == "cluster":
        d = np.sqrt(dx * dx + dz * dz) / w["radius"]
        cov = w["coverage"] * np.clip(1.0 - d * d, 0.0, 1.0)
    else:
        inside = np.clip((w["half_size"] - np.maximum(np.abs(dx), np.abs(dz))) / 300.0, 0.0, 1.0)
        cov = w["coverage"] * inside * inside * (3.0 - 2.0 * inside)
    img = np.zeros((T.MAP_SIZE, T.MAP_SIZE, 4), np.float32)
    img[..., 0] = cov
    img[..., 2] = w["type"]
    img[..., 3] = 1.0
    return img


def export_box(scene):
    w = scene["weather"]
    r = (w["radius"] if w["kind"] == "cluster" else w["half_size"]) + BOX_MARGIN
    return (CENTRE[0] - r, LAYER_BOTTOM, CENTRE[1] - r, CENTRE[0] + r, layer_top(scene), CENTRE[1] + r)


def crop_volume(path):
    """Shrinks a .vol (cloudsky-sim's: header of 48 bytes, x fastest) to its cloud's bounding
    box plus one empty voxel a side, so that Mitsuba's empty-space steps and memory stay
    small (a stratus deck fills the lowest fifth of the layer). Returns the new box."""
    with open(path, "rb") as f:
        header = f.read(48)
        data = np.fromfile(f, np.float32)
    nx, ny, nz = np.frombuffer(header[8:20], np.int32)
    box = np.frombuffer(header[24:48], np.float32).astype(np.float64)
    grid = data.reshape(nz, ny, nx)
    voxel = (box[3:] - box[:3]) / np.array([nx, ny, nz])
    lo, hi = [], []
    for axis, n in ((2, nx), (1, ny), (0, nz)):  # x, y, z
        occupied = np.nonzero(grid.max(axis=tuple(a for a in range(3) if a != axis)) > 0)[0]
        lo.append(max(int(occupied[0]) - 1, 0))
        hi.append(min(int(occupied[-1]) + 2, n))
    cropped = np.ascontiguousarray(grid[lo[2]:hi[2], lo[1]:hi[1], lo[0]:hi[0]])
    new_box = [box[k] + lo[k] * voxel[k] for k in range(3)] + [box[k] + hi[k] * voxel[k] for k in range(3)]
    with open(path, "wb") as f:
        f.write(header[:8])
        f.write(np.array([hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2], 1], np.int32).tobytes())
        f.write(np.array(new_box, np.float32).tobytes())
        f.write(cropped.tobytes())
    return tuple(float(v) for v in np.array(new_box, np.float32))


def volume_box(path):
    with open(path, "rb") as f:
        header = f.read(48)
    return tuple(float(v) for v in np.frombuffer(header[24:48], np.float32))


def cloud_layer(path, scale=2):
    """The EXR's cloud layer (rgb, opacity) at `scale` x `scale` the truth's size, box-filtered to its pixels."""
    import OpenEXR
    with OpenEXR.File(path) as f:
        c = np.asarray(f.channels()["cloud"].pixels, np.float32)
    h, w = c.shape[0] // scale, c.shape[1] // scale
    c = c.reshape(h, scale, w, scale, 4).mean(axis=(1, 3))
    return c[..., :3], c[..., 3]


def noise_of(a, b):
    """truth.py's estimate: the Monte Carlo noise left in the mean of two independent halves."""
    mean = 0.5 * (a + b)
    return 0.5 * T.rel_rmse(a, b) * float(np.sqrt((b ** 2).sum() / max((mean ** 2).sum(), 1e-30)))


def scores(ours, truth_image, noise):
    e = T.rel_rmse(ours, truth_image)
    return {"mean_ratio": float(ours.mean() / truth_image.mean()), "rel_rmse": e,
            "rel_rmse_less_noise": T.corrected(e, noise), "noise": noise}


def binned(ours, truth_image, opacity):
    """ours / truth summed over the pixels of each opacity bin (channels summed)."""
    out = []
    for lo, hi in zip(OPACITY_BINS[:-1], OPACITY_BINS[1:]):
        sel = (opacity >= lo) & (opacity < hi)
        o, t = float(ours[sel].sum()), float(truth_image[sel].sum())
        out.append({"opacity": [lo, min(hi, 1.0)], "pixels": int(sel.sum()), "ours": o, "truth": t,
                    "ratio": o / t if t > 0 else None})
    return out


class Runner:
    def __init__(self, args):
        self.args = args
        self.width, self.height = args.width, args.height

    def path(self, name):
        return os.path.join(self.args.out, name)

    def mitsuba(self, name, scene, kind, vol, box, settings, spp, depth, env, with_sun):
        """Two halves of spp/2, cached as .npz (a, b, seconds)."""
        path = self.path(f"mitsuba_{kind}_{name}_{self.width}x{self.height}_{spp}spp.npz")
        if os.path.exists(path):
            d = np.load(path)
            return d["a"], d["b"], float(d["seconds"])
        start = time.time()
        halves = [T.mitsuba_render(scene, vol, box, settings, self.width, self.height, spp // 2, depth,
                                   self.args.variant, seed=seed, sky=env, with_sun=with_sun) for seed in (1, 2)]
        seconds = time.time() - start
        np.savez(path, a=halves[0], b=halves[1], seconds=seconds)
        print(f"  mitsuba {kind}: {seconds:.1f} s", flush=True)
        return halves[0], halves[1], seconds

    def ours(self, name, label, cmd_tail, render, scale=2):
        """A render of ours at 2x2 the truth's size, cached as EXR (seconds in a .json beside)."""
        path = self.path(f"{label}_{name}_{self.width}x{self.height}.exr")
        meta = path + ".json"
        if not (os.path.exists(path) and os.path.exists(meta)):
            start = time.time()
            render(path)
            with open(meta, "w") as f:
                json.dump({"seconds": time.time() - start, "command": cmd_tail}, f)
        with open(meta) as f:
            seconds = json.load(f)["seconds"]
        rgb, opacity = cloud_layer(path, scale)
        return rgb, opacity, seconds

    def reference(self, name, label, scene, weather, settings):
        model = self.args.reference_model.split()
        def render(path):
            k = self.args.reference_scale
            cmd = [self.args.sim, "--reference", "--width", str(k * self.width), "--height", str(k * self.height),
                   "--out", path, "--reference-step", str(self.args.step), "--reference-light-step",
                   str(self.args.light_step)] + model + T.sim_common(scene, weather, settings)
            subprocess.run(cmd, check=True, stdout=subprocess.PIPE)
        a = self.args
        if (a.reference_scale, a.step, a.light_step) != (2, 4.0, 4.0):  # not the cached full form's renders
            label = f"{label}_k{a.reference_scale}s{a.step:g}l{a.light_step:g}"
        if a.reference_label:
            label = f"{label}_{a.reference_label}"
        return self.ours(name, label, settings, render, self.args.reference_scale)

    def preset(self, name, label, scene, weather, settings, preset):
        def render(path):
            T.preset_render(self.args.sim, scene, weather, settings, preset, self.width, self.height, path,
                            self.args.frames)
        return self.ours(name, label, settings, render)

    def scene(self, name):
        scene = SCENES[name]
        a = self.args
        wtag = weather_tag(scene["weather"])
        weather = self.path(f"weather_{wtag}.exr")
        if not os.path.exists(weather):
            T.write_exr(weather, weather_image(scene["weather"]))
        voxel = scene.get("voxel", 10.0)
        vol = self.path(f"density_{wtag}_top{layer_top(scene):g}_{voxel:g}m.vol")
        settings = scene_settings(scene)
        if not os.path.exists(vol):
            start = time.time()
            full_box = export_box(scene)
            cmd = [a.sim, "--export-density", vol, "--box", ",".join(str(b) for b in full_box), "--voxel", str(voxel)]
            subprocess.run(cmd + T.sim_common(scene, weather, settings), check=True, stdout=subprocess.PIPE)
            crop_volume(vol)
            print(f"  density export {time.time() - start:.1f} s", flush=True)
        box = volume_box(vol)
        middle = 0.5 * (LAYER_BOTTOM + layer_top(scene))
        sun_intensity = T.BASE_SETTINGS["sun_intensity"]
        env, sun_color = T.sky_environment(a.sky_tool, scene, sun_intensity, T.SKY_GROUND_ALBEDO, a.out,
                                           layer_middle=middle)
        sun_scale = sun_color / sun_intensity  # Mitsuba's white sun -> the sun's colour at the layer
        entry = {"half": scene["half"], "scene": {k: v for k, v in scene.items() if k != "half"},
                 "export_box_m": box, "voxel_m": voxel, "sun_at_layer_rgb": [float(c) for c in sun_color]}
        spp = scene.get("spp", a.spp)
        ms_a, ms_b, ms_s = self.mitsuba(name, scene, "ms", vol, box, settings, spp, -1, None, True)
        sky_a, sky_b, sky_s = self.mitsuba(name, scene, "skyonly", vol, box, settings, spp, -1, env, False)
        ms_a, ms_b = ms_a * sun_scale, ms_b * sun_scale
        truths = {"octaves": (ms_a, ms_b), "ambient": (sky_a, sky_b), "full": (ms_a + sky_a, ms_b + sky_b)}
        entry["mitsuba"] = {"spp": spp, "variant": a.variant, "seconds_sun": ms_s, "seconds_sky": sky_s,
                            "noise": {k: noise_of(*v) for k, v in truths.items()}}
        sun_rgb, opacity, sun_s = self.reference(name, "ref_sun", scene, weather, settings)
        full_rgb, _, full_s = self.reference(name, "ref_full", scene, weather, scene_settings(scene, ambient=1))
        ours = {"octaves": sun_rgb, "ambient": full_rgb - sun_rgb, "full": full_rgb}
        entry["reference_seconds"] = {"sun": sun_s, "full": full_s}
        entry["cloud_pixels"] = int((opacity >= OPACITY_BINS[0]).sum())
        entry["mean_opacity"] = float(opacity.mean())
        if a.ss_spp and scene.get("ss", True):
            ss_a, ss_b, ss_s = self.mitsuba(name, scene, "ss", vol, box, settings, a.ss_spp, 2, None, True)
            single, _, _ = self.reference(name, "ref_single", scene, weather,
                                          scene_settings(scene, scattering_octaves=1))
            ss_a, ss_b = ss_a * sun_scale, ss_b * sun_scale
            entry["single_vs_ss"] = scores(single, 0.5 * (ss_a + ss_b), noise_of(ss_a, ss_b))
            entry["single_vs_ss"]["spp"] = a.ss_spp
        terms = {}
        for term in ("octaves", "ambient", "full"):
            t_mean = 0.5 * (truths[term][0] + truths[term][1])
            terms[term] = scores(ours[term], t_mean, entry["mitsuba"]["noise"][term])
            terms[term]["opacity_bins"] = binned(ours[term], t_mean, opacity)
        if a.preset:
            # The preset's own light march (light_distance_m from the preset), as a host gets it.
            gpu_settings = {k: v for k, v in scene_settings(scene, ambient=1).items() if k != "light_distance_m"}
            preset_label = f"gpu_{a.preset}" + (f"_{a.preset_label}" if a.preset_label else "")
            gpu_rgb, _, gpu_s = self.preset(name, preset_label, scene, weather, gpu_settings, a.preset)
            t_mean = 0.5 * (truths["full"][0] + truths["full"][1])
            terms[a.preset] = scores(gpu_rgb, t_mean, entry["mitsuba"]["noise"]["full"])
            terms[a.preset]["opacity_bins"] = binned(gpu_rgb, t_mean, opacity)
            terms[a.preset]["seconds"] = gpu_s
            # The preset's own discretisation error: against the reference (0.3's measure).
            terms[a.preset]["vs_reference"] = {"mean_ratio": float(gpu_rgb.mean() / full_rgb.mean()),
                                               "rel_rmse": T.rel_rmse(gpu_rgb, full_rgb)}
        entry["terms"] = terms
        line = f"{name:20s} {scene['half']:5s}"
        for term, sc in terms.items():
            line += f" | {term} {sc['mean_ratio']:.3f} {100 * sc['rel_rmse_less_noise']:.1f}%"
        if "single_vs_ss" in entry:
            line += f" | ss {entry['single_vs_ss']['mean_ratio']:.3f} {100 * entry['single_vs_ss']['rel_rmse']:.1f}%"
        print(line, flush=True)
        return entry


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sim", required=True, help="cloudsky-sim")
    ap.add_argument("--sky-tool", required=True, help="cloudsky-sky-environment")
    ap.add_argument("--out", required=True, help="cache and output directory")
    ap.add_argument("--scenes", default=",".join(SCENES))
    ap.add_argument("--width", type=int, default=64)
    ap.add_argument("--height", type=int, default=40)
    ap.add_argument("--spp", type=int, default=512, help="Mitsuba's samples per pixel, each multiple-scattering render")
    ap.add_argument("--ss-spp", type=int, default=0, help="also validate single scattering at this spp (0: no)")
    ap.add_argument("--variant", default="scalar_rgb")
    ap.add_argument("--step", type=float, default=4.0, help="our reference's view step (m)")
    ap.add_argument("--light-step", type=float, default=4.0, help="our reference's light step (m)")
    ap.add_argument("--reference-model", default="",
                    help="more cloudsky-sim flags for our reference renders: a lighting model on trial, e.g. "
                         "'--reference-column-incidence 0.5' (csk_reference_lighting); give --reference-label too")
    ap.add_argument("--reference-scale", type=int, default=2,
                    help="our reference renders at this many times the truth's size a side, box-filtered (1: faster, "
                         "for trying models)")
    ap.add_argument("--reference-label", default="", help="cache label of those renders (default: the 0.5.2 model's)")
    ap.add_argument("--preset", default="high", help="a preset scored against the full truth on the GPU ('' none)")
    ap.add_argument("--frames", type=int, default=16, help="frames of a still camera for the preset")
    ap.add_argument("--preset-label", default="",
                    help="cache label of the preset's renders too (a build or an environment variable on trial, "
                         "e.g. CLOUDSKY_COLUMN_INCIDENCE=on)")
    ap.add_argument("--json", default="", help="write the table here too (default DIR/truth_set.json)")
    ap.add_argument("--export-test-data", default="",
                    help="DIR: write the cached truths of --scenes (the sun alone, white; the sky alone) as the raw "
                         "float32 RGB rows (top to bottom) tests/unit/test_lighting.cpp reads, instead of rendering")
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    if args.export_test_data:
        os.makedirs(args.export_test_data, exist_ok=True)
        for name in args.scenes.split(","):
            spp = SCENES[name].get("spp", args.spp)
            for kind, label in (("ms", "ms"), ("skyonly", "sky")):
                d = np.load(os.path.join(args.out, f"mitsuba_{kind}_{name}_{args.width}x{args.height}_{spp}spp.npz"))
                image = (0.5 * (d["a"] + d["b"])).astype("<f4")
                path = os.path.join(args.export_test_data, f"mitsuba_{label}_{name}_{args.width}x{args.height}.f32")
                image.tofile(path)
                print(f"{path}: mean {image.mean():.5f}, noise {noise_of(d['a'], d['b']):.4f}")
        return
    report = {"device": "CPU (this machine) for Mitsuba and the reference; the preset on whatever Vulkan device "
                        "cloudsky-sim picks (lavapipe here)",
              "width": args.width, "height": args.height, "reference_size": [2 * args.width, 2 * args.height],
              "reference_step_m": args.step, "reference_light_step_m": args.light_step, "spp": args.spp,
              "ss_spp": args.ss_spp, "variant": args.variant, "preset_frames": args.frames,
              "opacity_bins": OPACITY_BINS, "scenes": {}}
    out_json = args.json or os.path.join(args.out, "truth_set.json")
    if os.path.exists(out_json):
        with open(out_json) as f:
            report["scenes"] = json.load(f).get("scenes", {})
    for name in args.scenes.split(","):
        print(name, flush=True)
        report["scenes"][name] = runner_scene(args, name)
        with open(out_json, "w") as f:  # after every scene: a cut-off run keeps what it did
            json.dump(report, f, indent=1)


def runner_scene(args, name):
    return Runner(args).scene(name)


if __name__ == "__main__":
    main()
