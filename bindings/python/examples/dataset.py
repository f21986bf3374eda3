"""Renders a labelled dataset: random views of random skies, each an image and its cloud
mask (the cloud opacity, 1 - transmittance), with the parameters in labels.jsonl.

The weather map is made here with numpy (periodic smooth noise: coverage in R, cloud type
in B) and handed to the renderer with update_weather; a new one every 10 samples.

    python dataset.py out/dataset --count 100 --size 256x144

For every sample: NNNNN_image.png (tone-mapped colour), NNNNN_mask.png (opacity * 255),
NNNNN.npz (the float32 image and opacity), and a line of labels.jsonl.
"""

import argparse
import json
import pathlib

import numpy as np

import cloudsky
from pngio import tone_map, write_png


def random_weather(rng: np.random.Generator, size: int) -> np.ndarray:
    """A (size, size, 4) float32 weather map: smooth periodic noise (filtered in Fourier
    space, so it tiles like the map), R coverage 0..1, B cloud type 0..1."""

    def smooth(scale: float) -> np.ndarray:
        f = np.fft.fftfreq(size)
        k = np.hypot(*np.meshgrid(f, f))
        spectrum = np.fft.fft2(rng.standard_normal((size, size))) * np.exp(-((k * size / scale) ** 2))
        field = np.fft.ifft2(spectrum).real
        return (field - field.mean()) / (field.std() + 1e-12)

    texels = np.zeros((size, size, 4), np.float32)
    amount = rng.uniform(-0.3, 0.3)  # overcast .. scattered
    texels[..., 0] = np.clip(0.45 + amount + 0.35 * smooth(24.0), 0.0, 1.0)
    texels[..., 2] = np.clip(0.5 + 0.4 * smooth(8.0), 0.0, 1.0)
    return texels


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out", type=pathlib.Path)
    parser.add_argument("--count", type=int, default=100)
    parser.add_argument("--size", default="256x144", help="WIDTHxHEIGHT")
    parser.add_argument("--frames", type=int, default=1, help="frames per sample")
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args()
    width, height = (int(v) for v in args.size.split("x"))
    args.out.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(args.seed)

    # Every pixel marched every frame (temporal_pattern 1, no history) without the per-pixel
    # jitter, whose noise only a history averages away: each sample stands alone, clean. With
    # the preset's temporal pattern and jitter instead (drop these two settings), render enough
    # frames per sample for the history to fill in (--frames 32).
    settings = {"temporal_pattern": 1, "jitter": "off"}
    with cloudsky.Renderer(width, height, preset="medium", settings=settings) as renderer, open(
        args.out / "labels.jsonl", "w"
    ) as labels:
        for i in range(args.count):
            if i % 10 == 0:
                renderer.update_weather(random_weather(rng, renderer.weather_map_size))
            # The look changes per sample (a new `seed` would regenerate the noise volumes too).
            renderer.set(coverage=float(rng.uniform(0.6, 1.4)), erosion=float(rng.uniform(0.2, 0.9)))
            view = {
                "camera": [float(rng.uniform(-3e4, 3e4)), float(rng.uniform(200.0, 1400.0)), float(rng.uniform(-3e4, 3e4))],
                "yaw": float(rng.uniform(0.0, 360.0)),
                "pitch": float(rng.uniform(-2.0, 30.0)),
                "fov": float(rng.uniform(40.0, 80.0)),
                "sun": [float(rng.uniform(0.0, 360.0)), float(rng.uniform(3.0, 70.0))],
                "time": float(i * 10.0),
            }
            # An unrelated view: no history to carry over.
            image = renderer.render(**view, frames=args.frames, reset_history=True)
            opacity = image[..., 3]
            stem = f"{i:05d}"
            write_png(args.out / f"{stem}_image.png", tone_map(image[..., :3]))
            write_png(args.out / f"{stem}_mask.png", np.rint(opacity * 255.0).astype(np.uint8))
            np.savez_compressed(args.out / f"{stem}.npz", image=image[..., :3], opacity=opacity)
            effective = renderer.settings()
            label = {"sample": stem, **view, "coverage": effective["coverage"], "erosion": effective["erosion"],
                     "cloud_fraction": float((opacity > 0.5).mean())}
            labels.write(json.dumps(label) + "\n")
    print(f"wrote {args.count} samples to {args.out}")


if __name__ == "__main__":
    main()
