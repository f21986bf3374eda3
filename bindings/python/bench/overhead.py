"""What the Python layer costs per frame, against the C++ host's own loop.

    python bench/overhead.py [--size 256x144] [--frames 50] [--preset high]

On one Renderer (warmed up), the same frames three ways, wall clock:
  python:   Renderer.render(frames=1) per frame: argument checks, numpy arrays, ctypes,
            the shim's render of one frame and its read-back;
  ctypes:   the shim's pyhost_render(frames=1) per frame with prebuilt ctypes arguments and
            buffers: the same C++ work (render, wait, read back) without the Python layer;
  C++ loop: one pyhost_render(frames=N): the host renders N frames with two in flight and
            reads back only the last (what cloudsky-sim does).
python - ctypes is the Python layer's overhead per frame; ctypes - C++ loop is what
reading back every frame (and waiting for it) costs, in C++. As the GPU time varies more
than the overhead between runs (lavapipe shares the CPU), the python way also times its
own pyhost_render calls: Renderer.render's wall time minus the time inside the shim is the
Python layer's cost, frame by frame; and with the shim's call replaced by a stub that
returns at once, what the Python code alone costs.
"""

import argparse
import ctypes
import statistics
import time

import numpy as np

import cloudsky
from cloudsky import _native as N


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", default="256x144")
    parser.add_argument("--frames", type=int, default=50)
    parser.add_argument("--preset", default="high")
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    width, height = (int(v) for v in args.size.split("x"))
    n = args.frames

    with cloudsky.Renderer(width, height, args.preset) as r:
        print(f"device: {r.device_name}; {width}x{height}, preset {args.preset}, {n} frames, best of {args.repeats}")
        frame = [0]

        def next_time() -> float:
            frame[0] += 1
            return frame[0] / 60.0

        for _ in range(10):  # warm-up: noise generation, pipelines, history
            r.render(time=next_time())

        inside = []
        shim_render = N.pyhost_render

        def timed_render(*a):
            t0 = time.perf_counter()
            rc = shim_render(*a)
            inside.append(time.perf_counter() - t0)
            return rc

        layer = []

        def python_way() -> list:
            out = []
            N.pyhost_render = timed_render
            try:
                for _ in range(n):
                    t0 = time.perf_counter()
                    r.render(time=next_time())
                    out.append(time.perf_counter() - t0)
                    layer.append(out[-1] - inside[-1])
            finally:
                N.pyhost_render = shim_render
            return out

        session = r._session
        color = np.empty((height, width, 4), np.float32)
        cloud = np.empty_like(color)
        camera = (ctypes.c_double * 3)(0.0, 350.0, 0.0)
        velocity = (ctypes.c_double * 3)(0.0, 0.0, 0.0)
        error = ctypes.create_string_buffer(256)
        color_p, cloud_p = color.ctypes.data, cloud.ctypes.data

        def ctypes_way() -> list:
            out = []
            for _ in range(n):
                t = next_time()
                t0 = time.perf_counter()
                rc = N.pyhost_render(session, camera, 0.0, 8.0, 60.0, 35.0, 25.0, t, 60.0, velocity, 1, 0,
                                     color_p, cloud_p, error, 256)
                out.append(time.perf_counter() - t0)
                assert rc == 0, error.value
            return out

        def loop_way() -> list:
            t = next_time()
            frame[0] += n
            t0 = time.perf_counter()
            rc = N.pyhost_render(session, camera, 0.0, 8.0, 60.0, 35.0, 25.0, t, 60.0, velocity, n, 0,
                                 color_p, cloud_p, error, 256)
            assert rc == 0, error.value
            return [(time.perf_counter() - t0) / n] * n

        results = {"python": [], "ctypes": [], "C++ loop": []}
        for _ in range(args.repeats):
            for name, way in (("python", python_way), ("ctypes", ctypes_way), ("C++ loop", loop_way)):
                results[name].append(statistics.mean(way()))
        best = {name: min(v) * 1e3 for name, v in results.items()}
        for name, ms in best.items():
            print(f"  {name:9s} {ms:8.3f} ms per frame (mean of {n}, best of {args.repeats} runs)")
        print(f"  Python layer overhead: {(best['python'] - best['ctypes']) * 1e3:.1f} us per frame "
              f"({100.0 * (best['python'] - best['ctypes']) / best['ctypes']:.1f} % of the ctypes frame)")
        print(f"  Python layer, measured inside Renderer.render: median {statistics.median(layer) * 1e6:.1f} us, "
              f"p95 {sorted(layer)[int(0.95 * (len(layer) - 1))] * 1e6:.1f} us per frame")
        N.pyhost_render = lambda *a: 0
        try:
            calls = 2000
            t0 = time.perf_counter()
            for _ in range(calls):
                r.render(time=next_time())
            stub = (time.perf_counter() - t0) / calls
        finally:
            N.pyhost_render = shim_render
        print(f"  Python code alone (shim stubbed out): {stub * 1e6:.1f} us per call")
        print(f"  per-frame read-back and wait (C++): {best['ctypes'] - best['C++ loop']:.3f} ms per frame")
        print(f"  GPU time of the last frame: {r.timings()}")


if __name__ == "__main__":
    main()
