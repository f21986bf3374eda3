"""Frames: shapes and dtypes, equality with cloudsky-sim's EXR, timings, history."""

import subprocess

import numpy as np
import pytest

import cloudsky

from conftest import HEIGHT, WIDTH, assert_no_validation_messages, make_renderer


def test_shape_dtype_and_range(shared):
    image = shared.render()
    assert image.shape == (HEIGHT, WIDTH, 4) and image.dtype == np.float32
    assert image.flags.c_contiguous
    assert np.isfinite(image).all()
    assert (image[..., :3] >= 0).all()
    opacity = image[..., 3]
    assert (opacity >= 0).all() and (opacity <= 1).all() and opacity.max() > 0.1  # the default sky has cloud


def test_return_cloud(shared):
    image, cloud = shared.render(time=0.5, return_cloud=True)
    assert cloud.shape == image.shape and cloud.dtype == np.float32
    np.testing.assert_array_equal(image[..., 3], cloud[..., 3])
    assert not np.shares_memory(image, cloud)


def test_one_shot_render():
    image = cloudsky.render(width=48, height=20, preset="low", sun=(90, 10), settings={"coverage": 0.5})
    assert image.shape == (20, 48, 4) and image.dtype == np.float32 and np.isfinite(image).all()


def read_exr(path):
    """R, G, B and cloud.A of an EXR, with the OpenEXR module's new API or its old one."""
    import OpenEXR

    if hasattr(OpenEXR, "File"):
        channels = OpenEXR.File(str(path)).channels()
        rgb = channels["RGB"].pixels if "RGB" in channels else np.dstack([channels[c].pixels for c in "RGB"])
        cloud_a = channels["cloud"].pixels[..., 3] if "cloud" in channels else channels["cloud.A"].pixels
        return np.asarray(rgb, np.float32), np.asarray(cloud_a, np.float32)
    import Imath

    f = OpenEXR.InputFile(str(path))
    window = f.header()["dataWindow"]
    w, h = window.max.x - window.min.x + 1, window.max.y - window.min.y + 1
    pt = Imath.PixelType(Imath.PixelType.FLOAT)
    get = lambda c: np.frombuffer(f.channel(c, pt), np.float32).reshape(h, w)  # noqa: E731
    return np.dstack([get(c) for c in "RGB"]), get("cloud.A")


# With several frames in flight, whether a frame finds the view's history usable depends on
# whether the GPU has finished the first frame when it is recorded (the library proves the
# history images' layouts from a completed frame): multi-frame comparisons keep one frame in
# flight, so that every frame is recorded after the previous one finished.
VIEWS = {
    "defaults": ([], {}, {}),
    "moved": (
        ["--preset", "medium", "--set", "coverage=0.7", "--set", "jitter=off", "--camera", "120,900,-300",
         "--velocity", "40,0,-60", "--yaw", "30", "--pitch", "5", "--fov", "50", "--sun-azimuth", "80",
         "--sun-elevation", "15", "--time", "3", "--frames", "3", "--fps", "30", "--frames-in-flight", "1"],
        {"preset": "medium", "settings": {"coverage": 0.7, "jitter": "off"}, "frames_in_flight": 1},
        {"camera": (120, 900, -300), "velocity": (40, 0, -60), "yaw": 30, "pitch": 5, "fov": 50, "sun": (80, 15),
         "time": 3, "frames": 3, "fps": 30},
    ),
}


@pytest.mark.parametrize("view", sorted(VIEWS))
def test_equals_cloudsky_sim_exr(view, sim, tmp_path):
    pytest.importorskip("OpenEXR", reason="the OpenEXR Python module is not installed (pip install OpenEXR)")
    cli_args, renderer_args, render_args = VIEWS[view]
    out = tmp_path / "sim.exr"
    subprocess.run(
        # The binding's views have no cloud shadow map; the sim's have one by default.
        [str(sim), "--headless", "--width", str(WIDTH), "--height", str(HEIGHT), "--scene", "none",
         "--cloud-shadows", "off", "--out", str(out)]
        + cli_args,
        check=True,
        capture_output=True,
    )
    rgb, cloud_a = read_exr(out)
    with make_renderer(**renderer_args) as r:
        image = r.render(**render_args)
        assert_no_validation_messages(r)
    np.testing.assert_array_equal(image[..., :3], rgb)
    np.testing.assert_array_equal(image[..., 3], cloud_a)


def test_timings(shared):
    shared.render(time=1.0)
    t = shared.timings()
    assert "clouds" in t and "total" in t
    assert all(isinstance(v, float) and v >= 0 for v in t.values())
    assert t["total"] > 0


def test_memory_usage_and_device(shared):
    m = shared.memory_usage()
    assert m["gpu_bytes"] >= m["gpu_noise_bytes"] + m["gpu_weather_bytes"] > 0
    assert shared.device_name


def test_many_frames_in_one_call_equal_frame_by_frame():
    """Renderer keeps the context and the temporal history between calls: eight calls of one
    frame are the eight frames of one call (one frame in flight: see VIEWS)."""
    camera, velocity, fps = np.array([0.0, 1200.0, 0.0]), np.array([0.0, 0.0, -150.0]), 30.0
    with make_renderer(frames_in_flight=1) as a, make_renderer(frames_in_flight=1) as b:
        together = a.render(camera=camera, velocity=velocity, fps=fps, frames=8)
        for k in range(8):
            t = k / fps
            one = b.render(camera=camera + velocity * t, time=t, fps=fps)
        np.testing.assert_array_equal(together, one)
        assert_no_validation_messages(a)
        assert_no_validation_messages(b)


def test_still_camera_converges(fresh):
    """32 frames of a still camera (no wind): the temporal history fills in and the change
    from frame to frame falls."""
    fresh.set(wind_speed_mps=0.0)
    previous, changes = None, []
    for k in range(32):
        image = fresh.render(time=k / 60.0, reset_history=(k == 0))
        if previous is not None:
            changes.append(float(np.abs(image - previous).mean()))
        previous = image
    early, late = np.mean(changes[:4]), np.mean(changes[-8:])
    assert late < 0.1 * early, f"frame-to-frame change: first {early:.3g}, last {late:.3g}: {changes}"


def test_a_flight_converges(fresh):
    """A slow flight (40 frames at 60 fps, 30 m/s sideways): the history follows the camera,
    so the flight's last frame is close to 32 still frames at its final pose, far closer than
    a frame without history there."""
    fresh.set(wind_speed_mps=0.0)
    camera, velocity, fps = np.array([0.0, 350.0, 0.0]), np.array([30.0, 0.0, 0.0]), 60.0
    flight = fresh.render(camera=camera, velocity=velocity, fps=fps, frames=40, reset_history=True)
    end = camera + velocity * 39 / fps
    for k in range(32):
        still = fresh.render(camera=end, time=k / fps, reset_history=(k == 0))
    first = fresh.render(camera=end, reset_history=True)
    flight_error, first_error = float(np.abs(flight - still).mean()), float(np.abs(first - still).mean())
    print(f"flight: mean abs difference to the converged still frame {flight_error:.4g}, one frame {first_error:.4g}")
    assert flight_error < 0.5 * first_error, f"flight {flight_error:.3g}, one frame {first_error:.3g}"


def test_settings_round_trip(fresh):
    fresh.set(coverage=0.25, seed=7, jitter="off")
    s = fresh.settings()
    assert s["coverage"] == 0.25 and s["seed"] == 7 and s["jitter"] == 1
    fresh.set_preset("low", coverage=0.5)
    s = fresh.settings()
    assert s["preset"] == cloudsky.presets().index("low") + 1 and s["coverage"] == 0.5
    assert fresh.render().shape == (HEIGHT, WIDTH, 4)


def test_threads_share_a_renderer(shared):
    """Calls from several threads are serialised by the renderer's lock."""
    import threading

    errors = []

    def work(offset):
        try:
            for k in range(4):
                assert shared.render(time=10.0 + offset + k / 60.0).shape == (HEIGHT, WIDTH, 4)
                shared.timings()
        except Exception as e:  # pragma: no cover - reported below
            errors.append(e)

    threads = [threading.Thread(target=work, args=(i,)) for i in range(3)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert errors == []
