"""Flies a camera through the cloud layer and writes one PNG per frame.

    python flight.py out/flight --frames 120 --size 640x360

One Renderer renders every frame, so the temporal history follows the camera the way it does
in an engine. The PNGs are tone-mapped like cloudsky-sim's (pngio.py: zlib only, no Pillow).
"""

import argparse
import math
import pathlib

import cloudsky
from pngio import tone_map, write_png


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("out", type=pathlib.Path)
    parser.add_argument("--frames", type=int, default=120)
    parser.add_argument("--size", default="640x360", help="WIDTHxHEIGHT")
    parser.add_argument("--fps", type=float, default=30.0)
    parser.add_argument("--preset", default="medium")
    args = parser.parse_args()
    width, height = (int(v) for v in args.size.split("x"))
    args.out.mkdir(parents=True, exist_ok=True)

    speed = 120.0  # m/s, toward -Z, climbing from below the layer (1500 m) into it
    with cloudsky.Renderer(width, height, preset=args.preset, settings={"coverage": 0.9}) as renderer:
        for k in range(args.frames):
            t = k / args.fps
            image = renderer.render(
                camera=(0.0, 1200.0 + 6.0 * speed * t / 10.0, -speed * t),
                yaw=10.0 * math.sin(0.2 * t),  # a gentle weave
                pitch=4.0,
                sun=(35.0, 20.0),
                time=t,
                fps=args.fps,
            )
            write_png(args.out / f"frame_{k:04d}.png", tone_map(image[..., :3]))
        print(f"wrote {args.frames} frames to {args.out}; last frame's GPU ms: {renderer.timings()}")


if __name__ == "__main__":
    main()
