"""What a dataset sample costs over a bare Renderer.render call, part by part.

    python bench/dataset.py [--size 256x144] [--preset medium] [--samples 20] [--outputs exr,png,mask,sky]

On one SampleRenderer (warmed up: its renderer made, the noise and the CPU reference's
tables built), the spec's samples one after another, wall clock (median over the samples):
  bare:    Renderer.render(frames=1) of the same views, settings unchanged, no files;
  sample:  SampleRenderer.render_to_files: settings (set_preset), weather map made and
           uploaded, the frame(s), the sky-only frame, the sun's transmittance (CPU
           reference), the labels, the files encoded and written, the record;
and the parts alone: the weather map, the sky frame, the sun transmittance, the encoding
and writing. sample - bare is the dataset's overhead per sample (outside Ray: Ray adds its
task round trip, measured by cloudsky-dataset's own rate).
"""

import argparse
import pathlib
import statistics
import tempfile
import time

import numpy as np

from cloudsky.dataset import _files, _render, _spec


def median_ms(values):
    return 1000.0 * statistics.median(values)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", default="256x144")
    parser.add_argument("--preset", default="medium")
    parser.add_argument("--samples", type=int, default=20)
    parser.add_argument("--outputs", default="exr,png,mask,sky")
    args = parser.parse_args()
    width, height = (int(v) for v in args.size.split("x"))
    outputs = args.outputs.split(",")
    spec = _spec.check({"samples": args.samples + 1, "resolution": [width, height], "preset": args.preset,
                        "outputs": outputs})
    sr = _render.SampleRenderer()
    params = [_spec.sample(spec, i) for i in range(args.samples + 1)]
    with tempfile.TemporaryDirectory() as tmp:
        out = pathlib.Path(tmp)
        sr.render_to_files(params[0], out, outputs, 0.5)  # warm-up: renderer, noise, reference tables
        r = sr.renderer(width, height, params[0]["weather"]["map_size"])
        print(f"{r.device_name}, {width}x{height}, preset {args.preset}, outputs {','.join(outputs)}, "
              f"{args.samples} samples")
        sample_s, bare_s, map_s, sky_s, sun_s, files_s = [], [], [], [], [], []
        for p in params[1:]:
            t = time.perf_counter()
            sr.render_to_files(p, out, outputs, 0.5)
            sample_s.append(time.perf_counter() - t)
            view = dict(camera=p["camera"], yaw=p["heading"], pitch=p["pitch"], fov=p["fov"], sun=p["sun"], time=p["time"])
            r.set(debug_output=_render.DEBUG_OUTPUT_NONE, coverage=1.0)
            t = time.perf_counter()
            image = r.render(**view, frames=1, reset_history=True)
            bare_s.append(time.perf_counter() - t)
            t = time.perf_counter()
            texels = _render.generated_map(p["weather"])
            map_s.append(time.perf_counter() - t)
            r.set(**_render.SKY_ONLY)
            t = time.perf_counter()
            r.render(**view, frames=1, reset_history=True)
            sky_s.append(time.perf_counter() - t)
            settings = _render._settings.build(p["preset"], _spec.BASE_SETTINGS, "bench")
            t = time.perf_counter()
            _render.sun_transmittance(settings, p, texels, 0.0)
            sun_s.append(time.perf_counter() - t)
            t = time.perf_counter()
            rgb = image[..., :3]
            if "exr" in outputs:
                _files.write(out / "bench.exr", _files.exr_bytes({"R": rgb[..., 0], "G": rgb[..., 1], "B": rgb[..., 2],
                                                                  "cloud.A": image[..., 3], "Z": image[..., 3],
                                                                  "sky.R": rgb[..., 0], "sky.G": rgb[..., 1],
                                                                  "sky.B": rgb[..., 2]}))
            for name in ("png", "sky"):
                if name in outputs:
                    _files.write(out / f"bench_{name}.png", _files.png_bytes(_files.tone_map(rgb)))
            if "mask" in outputs:
                _files.write(out / "bench_mask.png", _files.png_bytes(np.where(image[..., 3] > 0.5, 255, 0).astype(np.uint8)))
            files_s.append(time.perf_counter() - t)
    sr.close()
    sample, bare = median_ms(sample_s), median_ms(bare_s)
    print(f"sample {sample:.1f} ms, bare render {bare:.1f} ms: overhead {sample - bare:.1f} ms per sample "
          f"({sample / bare:.2f}x); {1000.0 / sample:.1f} samples/s on one renderer")
    print(f"  parts: weather map {median_ms(map_s):.1f} ms, sky frame {median_ms(sky_s):.1f} ms, "
          f"sun transmittance {median_ms(sun_s):.1f} ms, files {median_ms(files_s):.1f} ms")


if __name__ == "__main__":
    main()
