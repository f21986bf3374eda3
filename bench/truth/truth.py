#!/usr/bin/env python3
"""Physical ground truth for cloudsky's lighting: Mitsuba 3 path traces the density field
that cloudsky-sim exports, and our CPU reference renders the same views.

  python3 bench/truth/truth.py --sim build/sample_sim/cloudsky-sim --out DIR [--views NAMES]
                              [--spp N] [--variant llvm_ad_rgb|cuda_ad_rgb|scalar_rgb]

For each view: a weather map holding one cloud cluster (so nothing outside the exported box
casts light or shadow), the density over that box (cloudsky-sim --export-density, a Mitsuba
grid volume), Mitsuba renders limited to single scattering (max_depth 2) and with full
multiple scattering, and our reference (ambient 0, sun only, as Mitsuba sees it)
supersampled 2x2 to match Mitsuba's box-filtered pixels. Writes every image as EXR, a
side-by-side PNG and DIR/truth.json with the errors. Mitsuba is a bench-only dependency
(bench/truth/requirements.txt), never the library's.
"""
import argparse
import json
import math
import os
import subprocess
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))

# The world of every view: the default preset's layer (1500..4000 m) and period, one
# cumulus cluster centred at CLUSTER_XZ, an export box around it.
MAP_SIZE = 512
WORLD_PERIOD = 65536.0
CLUSTER_XZ = (0.0, -3000.0)

# name: cluster (peak coverage, radius m, cloud type), camera, view, sun, image size.
VIEWS = {
    "side": dict(coverage=0.8, radius=900.0, type=1.0, camera=(0.0, 2200.0, 1500.0), yaw=0.0, pitch=2.0,
                 fov=34.0, sun_azimuth=90.0, sun_elevation=20.0),
    "behind": dict(coverage=0.8, radius=900.0, type=1.0, camera=(0.0, 2200.0, 1500.0), yaw=0.0, pitch=2.0,
                   fov=34.0, sun_azimuth=180.0, sun_elevation=30.0),
    "toward": dict(coverage=0.8, radius=900.0, type=1.0, camera=(0.0, 2200.0, 1500.0), yaw=0.0, pitch=2.0,
                   fov=34.0, sun_azimuth=0.0, sun_elevation=12.0),
    "thin_side": dict(coverage=0.62, radius=900.0, type=1.0, camera=(0.0, 2200.0, 1500.0), yaw=0.0, pitch=2.0,
                      fov=34.0, sun_azimuth=90.0, sun_elevation=20.0),
}
BOX_MARGIN = 300.0  # metres around the cluster's footprint
HAS_OCTAVES = os.environ.get("CSK_TRUTH_NO_OCTAVES") is None


def world_box(view):
    r = view["radius"] + BOX_MARGIN
    cx, cz = CLUSTER_XZ
    return (cx - r, 1500.0, cz - r, cx + r, 4000.0, cz + r)


def weather_image(view):
    """R coverage, B type: a smooth disc of cloud at CLUSTER_XZ, zero elsewhere (so the
    exported box holds every cloud there is). Texel (i, j) covers world x, z around
    ((i + 0.5), (j + 0.5)) * period / size."""
    cell = WORLD_PERIOD / MAP_SIZE
    c = (np.arange(MAP_SIZE) + 0.5) * cell
    dx = (c[None, :] - CLUSTER_XZ[0] + WORLD_PERIOD / 2) % WORLD_PERIOD - WORLD_PERIOD / 2
    dz = (c[:, None] - CLUSTER_XZ[1] + WORLD_PERIOD / 2) % WORLD_PERIOD - WORLD_PERIOD / 2
    d = np.sqrt(dx * dx + dz * dz) / view["radius"]
    cov = view["coverage"] * np.clip(1.0 - d * d, 0.0, 1.0)
    img = np.zeros((MAP_SIZE, MAP_SIZE, 4), np.float32)
    img[..., 0] = cov
    img[..., 2] = view["type"]
    img[..., 3] = 1.0
    return img


def write_exr(path, rgba):
    import OpenEXR
    h, w = rgba.shape[:2]
    channels = {"R": rgba[..., 0].astype(np.float32), "G": rgba[..., 1].astype(np.float32),
                "B": rgba[..., 2].astype(np.float32)}
    if rgba.shape[2] > 3:
        channels["A"] = rgba[..., 3].astype(np.float32)
    OpenEXR.File({"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage}, channels).write(path)


def read_exr(path, names=("R", "G", "B", "A")):
    import OpenEXR
    with OpenEXR.File(path) as f:
        ch = f.channels()
        return np.stack([np.asarray(ch[n].pixels, np.float32) for n in names if n in ch], axis=-1)


def sim_common(view, weather_path, settings):
    args = ["--camera", ",".join(str(v) for v in view["camera"]), "--yaw", str(view["yaw"]),
            "--pitch", str(view["pitch"]), "--fov", str(view["fov"]),
            "--sun-azimuth", str(view["sun_azimuth"]), "--sun-elevation", str(view["sun_elevation"]),
            "--weather", weather_path, "--scene", "none", "--frames", "1"]
    for k, v in settings.items():
        args += ["--set", f"{k}={v}"]
    return args


def sun_vector(azimuth_deg, elevation_deg):
    a, e = math.radians(azimuth_deg), math.radians(elevation_deg)
    return (math.cos(e) * math.sin(a), math.sin(e), -math.cos(e) * math.cos(a))


def sky_environment(tool, view, sun_radiance, ground_albedo, out_dir, height=256, layer_middle=2750.0):
    """The world's light besides the sun as Mitsuba's lat-long environment (row 0 is +Y, u the
    azimuth from -Z toward +X): cloudsky's sky seen from the layer's middle, and below the
    horizon a diffuse ground of `ground_albedo` lit by the sun and that sky (no cloud
    shadows: the ambient model assumes the same). Written by cloudsky-sky-environment, which
    also gives the sun's radiance at the layer (rgb): what the clouds are lit by.
    `layer_middle`: the altitude the sky is seen from (the default layer's 1500..4000 m)."""
    suffix = "" if layer_middle == 2750.0 else f"_{layer_middle:g}m"
    path = os.path.join(out_dir, f"sky_env_{view['sun_azimuth']:g}_{view['sun_elevation']:g}{suffix}.f32")
    out = subprocess.run([tool, str(view["sun_azimuth"]), str(view["sun_elevation"]), f"{layer_middle:g}",
                          str(ground_albedo),
                          str(sun_radiance), str(height), path], check=True, stdout=subprocess.PIPE, text=True).stdout
    sun_color = np.array([float(v) for v in out.split()[1:4]], np.float32)
    return np.fromfile(path, np.float32).reshape(height, 2 * height, 3), sun_color


def mitsuba_render(view, vol_path, box, settings, width, height, spp, max_depth, variant, seed=0, sky=None,
                   with_sun=True):
    """`with_sun` False: the environment `sky` alone lights the cloud. A camera inside the box
    starts its rays in the cloud's medium (Mitsuba would otherwise start them in vacuum
    and see the box's faces from inside as the way out of the cloud)."""
    import mitsuba as mi
    mi.set_variant(variant)
    T = mi.ScalarTransform4f
    yaw, pitch = math.radians(view["yaw"]), math.radians(view["pitch"])
    fwd = (math.sin(yaw) * math.cos(pitch), math.sin(pitch), -math.cos(yaw) * math.cos(pitch))
    cam = view["camera"]
    sun = sun_vector(view["sun_azimuth"], view["sun_elevation"])
    lo, hi = box[:3], box[3:]
    size = [hi[k] - lo[k] for k in range(3)]
    scene_desc = {
        "type": "scene",
        "integrator": {"type": "volpath", "max_depth": max_depth, "rr_depth": 100000, "hide_emitters": True},
        "sensor": {
            "type": "perspective", "fov_axis": "y", "fov": view["fov"],
            "to_world": T().look_at(origin=cam, target=[cam[k] + fwd[k] for k in range(3)], up=[0, 1, 0]),
            "sampler": {"type": "independent", "sample_count": spp, "seed": seed},
            "film": {"type": "hdrfilm", "width": width, "height": height, "rfilter": {"type": "box"},
                     "pixel_format": "rgb"},
        },
        "cloud_medium": {
            "type": "heterogeneous",
            "albedo": 1.0,
            "scale": settings["absorption"],
            "sigma_t": {"type": "gridvolume", "filename": vol_path, "to_world": T().translate(list(lo)).scale(size)},
            "phase": {"type": "hg", "g": settings["phase_g"]},
        },
        "cloud": {
            "type": "cube", "bsdf": {"type": "null"},
            "to_world": T().translate([lo[k] + size[k] / 2 for k in range(3)]).scale([s / 2 for s in size]),
            "interior": {"type": "ref", "id": "cloud_medium"},
        },
    }
    if with_sun:
        scene_desc["sun"] = {"type": "directional", "direction": [-sun[0], -sun[1], -sun[2]],
                             "irradiance": {"type": "rgb", "value": settings.get("sun_rgb", settings["sun_intensity"])}}
    if all(lo[k] < cam[k] < hi[k] for k in range(3)):
        scene_desc["sensor"]["medium"] = {"type": "ref", "id": "cloud_medium"}
    if sky is not None:
        scene_desc["sky"] = {"type": "envmap", "bitmap": mi.Bitmap(sky)}
    image = mi.render(mi.load_dict(scene_desc), spp=spp)
    return np.array(image)[..., :3]


def export_density(sim, view, weather_path, vol_path, voxel, settings):
    box = world_box(view)
    cmd = [sim, "--export-density", vol_path, "--box", ",".join(str(b) for b in box), "--voxel", str(voxel)]
    cmd += sim_common(view, weather_path, settings)
    subprocess.run(cmd, check=True, stdout=subprocess.PIPE)
    return box


def reference_render(sim, view, weather_path, settings, width, height, out_path, step, light_step):
    """Our CPU reference at 2x2 the size, box-filtered to width x height (as Mitsuba's pixels)."""
    cmd = [sim, "--reference", "--width", str(2 * width), "--height", str(2 * height), "--out", out_path,
           "--reference-step", str(step), "--reference-light-step", str(light_step)]
    cmd += sim_common(view, weather_path, settings)
    start = time.time()
    subprocess.run(cmd, check=True, stdout=subprocess.PIPE)
    seconds = time.time() - start
    import OpenEXR
    with OpenEXR.File(out_path) as f:
        cloud = np.asarray(f.channels()["cloud"].pixels, np.float32)
    return cloud[..., :3].reshape(height, 2, width, 2, 3).mean(axis=(1, 3)), seconds


def preset_render(sim, view, weather_path, settings, preset, width, height, out_path, frames):
    """A preset on the GPU (whatever Vulkan device cloudsky-sim picks: lavapipe on a CPU
    machine), `frames` frames of a still camera (the temporal patterns converge), at 2x2 the
    size, box-filtered like the reference."""
    cmd = [sim, "--headless", "--preset", preset, "--width", str(2 * width), "--height", str(2 * height),
           "--out", out_path]
    cmd += sim_common(view, weather_path, settings)
    cmd[cmd.index("--frames") + 1] = str(frames)
    subprocess.run(cmd, check=True, stdout=subprocess.PIPE)
    import OpenEXR
    with OpenEXR.File(out_path) as f:
        cloud = np.asarray(f.channels()["cloud"].pixels, np.float32)
    return cloud[..., :3].reshape(height, 2, width, 2, 3).mean(axis=(1, 3))


def rel_rmse(image, truth_image):
    """The bench's relative RMSE: sqrt(sum (a - b)^2 / sum b^2) over pixels and channels."""
    return float(np.sqrt(((image - truth_image) ** 2).sum() / (truth_image ** 2).sum()))


def truth_pair(view, vol, box, settings, width, height, spp, max_depth, variant, path, sky=None):
    """Mitsuba's render as the mean of two independent halves; their difference estimates the
    Monte Carlo noise left in the mean (for a render of half the samples, the expected
    relative RMSE against the mean is the same as the mean's against the limit)."""
    if os.path.exists(path):
        data = np.load(path)
        return data["mean"], float(data["noise"]), float(data["seconds"])
    start = time.time()
    a = mitsuba_render(view, vol, box, settings, width, height, spp // 2, max_depth, variant, seed=1, sky=sky)
    b = mitsuba_render(view, vol, box, settings, width, height, spp // 2, max_depth, variant, seed=2, sky=sky)
    seconds = time.time() - start
    mean = 0.5 * (a + b)
    noise = 0.5 * rel_rmse(a, b) * float(np.sqrt((b ** 2).sum() / (mean ** 2).sum()))
    np.savez(path, mean=mean, noise=noise, seconds=seconds)
    write_exr(path.replace(".npz", ".exr"), mean)
    return mean, noise, seconds


def corrected(error, noise):
    """An error against a noisy truth, less the truth's own noise (they add in quadrature)."""
    return float(np.sqrt(max(error * error - noise * noise, 0.0)))


def to_png(path, images, exposure):
    from PIL import Image
    row = np.concatenate(images, axis=1)
    srgb = np.where(row * exposure <= 0.0031308, 12.92 * row * exposure,
                    1.055 * np.power(np.clip(row * exposure, 0.0031308, None), 1 / 2.4) - 0.055)
    Image.fromarray((np.clip(srgb, 0, 1) * 255 + 0.5).astype(np.uint8)).save(path)


# The sun-only world Mitsuba renders: no sky light, no ground, so our ambient is off. The
# light march reaches past the box (Mitsuba's shadow rays leave it).
SKY_GROUND_ALBEDO = 0.15  # the ambient model's ground_albedo default
BASE_SETTINGS = {"ambient": 0, "light_distance_m": 6000, "coverage": 1, "sun_intensity": 20, "absorption": 0.02,
                 "phase_g": 0.5, "aerial_perspective": "off"}


def fit(args):
    """Scores every combination of the --fit grid against Mitsuba's multiple scattering (sun
    only, cached by an earlier run) at half the resolution, and prints them best first."""
    import itertools
    grid = {}
    for part in args.fit.split(";"):
        key, _, values = part.partition("=")
        grid[key] = values.split(",")
    width, height = args.width // 2, args.height // 2
    results = []
    for combo in itertools.product(*grid.values()):
        extra = dict(zip(grid.keys(), combo))
        settings = dict(BASE_SETTINGS)
        settings.update(extra)
        errors, ratios = [], []
        for name in args.views.split(","):
            view = VIEWS[name]
            cluster = f"c{view['coverage']}_r{view['radius']}_t{view['type']}".replace(".", "p")
            weather = os.path.join(args.out, f"weather_{cluster}.exr")
            tag = f"{name}_{args.width}x{args.height}"
            truth_path = os.path.join(args.out, f"mitsuba_{args.fit_truth}_{tag}.npz")
            truth_image = np.load(truth_path)["mean"].reshape(height, 2, width, 2, 3).mean(axis=(1, 3))
            if args.fit_truth != "sky":  # sun only, rendered white: the sun's colour at the layer
                _, sun_color = sky_environment(args.sky_tool, view, BASE_SETTINGS["sun_intensity"],
                                               SKY_GROUND_ALBEDO, args.out)
                truth_image = truth_image * (sun_color / BASE_SETTINGS["sun_intensity"])
            ours, _ = reference_render(args.sim, view, weather, settings, width, height,
                                       os.path.join(args.out, "fit.exr"), args.step, args.light_step)
            errors.append(rel_rmse(ours, truth_image))
            ratios.append(float(ours.mean() / truth_image.mean()))
        results.append({"settings": extra, "rel_rmse": errors, "mean_ratio": ratios,
                        "score": float(np.mean(errors))})
        print(f"{extra}: rel RMSE {' '.join(f'{e:.3f}' for e in errors)}  mean ratio "
              f"{' '.join(f'{r:.3f}' for r in ratios)}", flush=True)
    results.sort(key=lambda r: r["score"])
    with open(os.path.join(args.out, f"fit_{args.fit_truth}.json"), "w") as f:
        json.dump(results, f, indent=2)
    print("best:", results[0])


def export_test_data(args):
    """Mitsuba's single-scattering renders, box-filtered to half the size, as the raw float32
    RGB rows (top to bottom) that tests/unit/test_lighting.cpp compares the reference with."""
    os.makedirs(args.export_test_data, exist_ok=True)
    width, height = args.width // 2, args.height // 2
    for name in args.views.split(","):
        data = np.load(os.path.join(args.out, f"mitsuba_ss_{name}_{args.width}x{args.height}.npz"))
        image = data["mean"].reshape(height, 2, width, 2, 3).mean(axis=(1, 3)).astype("<f4")
        path = os.path.join(args.export_test_data, f"mitsuba_ss_{name}_{width}x{height}.f32")
        image.tofile(path)
        print(f"{path}: mean {image.mean():.5f}, Monte Carlo noise of the full-size mean {float(data['noise']):.4f}")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--sim", required=True, help="cloudsky-sim")
    ap.add_argument("--out", required=True, help="output directory (Mitsuba renders are cached there)")
    ap.add_argument("--views", default=",".join(VIEWS))
    ap.add_argument("--width", type=int, default=128)
    ap.add_argument("--height", type=int, default=80)
    ap.add_argument("--voxel", type=float, default=10.0)
    ap.add_argument("--ss-spp", type=int, default=8192)
    ap.add_argument("--ms-spp", type=int, default=4096)
    ap.add_argument("--variant", default="scalar_rgb")
    ap.add_argument("--step", type=float, default=4.0, help="our reference's view step (m)")
    ap.add_argument("--light-step", type=float, default=4.0, help="our reference's light step (m)")
    ap.add_argument("--ours", action="append", default=[],
                    help="NAME@TRUTH:k=v,k=v: a configuration of ours (settings over the sun-only base) scored "
                         "against every truth, pictured beside TRUTH (ss, ms or sky); repeatable. "
                         "'single@ss' (one octave, no ambient) is always scored")
    ap.add_argument("--sky", action="store_true",
                    help="also render the truth lit by the sky and the ground (Mitsuba's environment from our "
                         "sky) as well as the sun, for configurations with an ambient")
    ap.add_argument("--sky-tool", required=True, help="cloudsky-sky-environment (the sky's light and the sun's colour)")
    ap.add_argument("--png", default="", help="side-by-side PNG directory (ours | Mitsuba)")
    ap.add_argument("--presets", default="",
                    help="P1,P2,...: also score these presets rendered on the GPU (cloudsky-sim, 16 frames), with "
                         "0.3's lighting and with 0.2's (one octave, the paper's ambient 1.2), against the sky truth")
    ap.add_argument("--only-presets", action="store_true", help="skip the reference configurations")
    ap.add_argument("--fit", default="",
                    help="KEY=V1,V2;KEY=...: score a grid of settings against the cached truth (--fit-truth) "
                         "at half the resolution instead")
    ap.add_argument("--fit-truth", default="ms", help="ms (sun only) or sky")
    ap.add_argument("--export-test-data", default="",
                    help="DIR: write the cached single-scattering truths at half size for the unit tests instead")
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    if args.fit:
        return fit(args)
    if args.export_test_data:
        return export_test_data(args)
    configs = {"single": ("ss", {"scattering_octaves": 1} if HAS_OCTAVES else {})}
    for spec in args.ours:
        head, _, kv = spec.partition(":")
        cname, _, truth_name = head.partition("@")
        configs[cname] = (truth_name or "ms", dict(item.split("=", 1) for item in kv.split(",") if item))
    report = {"device": "CPU (this machine)", "mitsuba_variant": args.variant, "width": args.width,
              "height": args.height, "voxel_m": args.voxel, "ss_spp": args.ss_spp, "ms_spp": args.ms_spp,
              "reference_step_m": args.step, "reference_light_step_m": args.light_step, "views": {}}
    for name in args.views.split(","):
        view = VIEWS[name]
        cluster = f"c{view['coverage']}_r{view['radius']}_t{view['type']}".replace(".", "p")
        weather = os.path.join(args.out, f"weather_{cluster}.exr")
        vol = os.path.join(args.out, f"density_{cluster}_{args.voxel:g}m.vol")
        if not os.path.exists(weather):
            write_exr(weather, weather_image(view))
        if not os.path.exists(vol):
            export_density(args.sim, view, weather, vol, args.voxel, BASE_SETTINGS)
        box = world_box(view)
        tag = f"{name}_{args.width}x{args.height}"
        truths = {}
        # The clouds are lit by the sun through the atmosphere above the layer: the truth's
        # sun-only renders (white, sun_intensity) are scaled to that colour channel by channel
        # (each channel's light transport is independent), and the sky render carries it.
        env, sun_color = sky_environment(args.sky_tool, view, BASE_SETTINGS["sun_intensity"], SKY_GROUND_ALBEDO,
                                         args.out)
        sun_scale = sun_color / BASE_SETTINGS["sun_intensity"]
        kinds = [("ss", 2, args.ss_spp, None), ("ms", -1, args.ms_spp, None)]
        if args.sky:
            kinds.append(("sky", -1, args.ms_spp, env))
        sky_settings = dict(BASE_SETTINGS, sun_rgb=[float(c) for c in sun_color])
        entry = {"ours": {}}
        for kind, depth, spp, env in kinds:
            image, noise, seconds = truth_pair(view, vol, box, BASE_SETTINGS if env is None else sky_settings,
                                               args.width, args.height, spp, depth, args.variant,
                                               os.path.join(args.out, f"mitsuba_{kind}_{tag}.npz"), env)
            if env is None:
                image = image * sun_scale
            truths[kind] = (image, noise)
            entry[f"mitsuba_{kind}"] = {"mean": float(image.mean()), "noise": noise, "seconds": seconds, "spp": spp}
        for cname, (picture, extra) in ({} if args.only_presets else configs).items():
            settings = dict(BASE_SETTINGS)
            settings.update(extra)
            path = os.path.join(args.out, f"ours_{cname}_{tag}.exr")
            ours, seconds = reference_render(args.sim, view, weather, settings, args.width, args.height, path,
                                             args.step, args.light_step)
            scores = {"settings": extra, "seconds": seconds, "mean": float(ours.mean())}
            line = f"{name:10s} {cname:12s}"
            for kind, (image, noise) in truths.items():
                e = rel_rmse(ours, image)
                scores[f"vs_{kind}"] = {"mean_ratio": float(ours.mean() / image.mean()), "rel_rmse": e,
                                        "rel_rmse_less_noise": corrected(e, noise)}
                line += f" | {kind}: mean {ours.mean() / image.mean():.3f} rmse {e:.4f} (noise {noise:.4f})"
            entry["ours"][cname] = scores
            print(line, flush=True)
            if args.png and picture in truths:
                os.makedirs(args.png, exist_ok=True)
                ref = truths[picture][0]
                to_png(os.path.join(args.png, f"truth_{name}_{cname}.png"), [ours, ref],
                       1.5 / max(float(np.percentile(ref, 99.5)), 1e-6))
        for preset in [p for p in args.presets.split(",") if p]:
            for label, extra in (("after", {"ambient": 1}),
                                 ("before", {"scattering_octaves": 1, "ambient_model": 1, "ambient": 1.2})):
                # The preset's own light march (its light_distance_m, 1200 m): what a host gets.
                settings = {k: v for k, v in BASE_SETTINGS.items() if k != "light_distance_m"}
                settings.update(extra)
                path = os.path.join(args.out, f"gpu_{preset}_{label}_{tag}.exr")
                ours = preset_render(args.sim, view, weather, settings, preset, args.width, args.height, path, 16)
                image, noise = truths["sky" if "sky" in truths else "ms"]
                e = rel_rmse(ours, image)
                entry["ours"][f"gpu_{preset}_{label}"] = {"mean_ratio": float(ours.mean() / image.mean()),
                                                          "rel_rmse": e, "rel_rmse_less_noise": corrected(e, noise)}
                print(f"{name:10s} gpu {preset:9s} {label:6s} mean {ours.mean() / image.mean():.3f} rmse {e:.4f}",
                      flush=True)
        report["views"][name] = entry
    with open(os.path.join(args.out, "truth.json"), "w") as f:
        json.dump(report, f, indent=2)


if __name__ == "__main__":
    main()
