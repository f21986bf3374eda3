"""cloudsky-dataset on a local Ray cluster that this module starts (2 CPUs): a failing
sample is reported by index with its error; a run with 2 workers, killed midway and resumed
(a truncated file rendered again, finished samples not), gives every sample bit-identical to
a run with 1 worker; a bad spec is refused naming the field; the manifest's rows are the
files on disk. Small images (64x36) and eleven samples: four runs on Ray in all (the
workers' start, a renderer and the CPU reference's noise tables each, is most of the time)."""

import io
import json
import pathlib
import signal
import struct
import subprocess
import sys
import time
import zlib

import numpy as np
import pytest

ray = pytest.importorskip("ray", reason="the dataset extra is not installed (pip install 'cloudsky[dataset]')")
pq = pytest.importorskip("pyarrow.parquet", reason="the dataset extra is not installed (pip install 'cloudsky[dataset]')")

import cloudsky  # noqa: E402
from cloudsky import dataset  # noqa: E402
from cloudsky.dataset import cli  # noqa: E402
from cloudsky.dataset._spec import sun_from_place  # noqa: E402

# Every weather kind, a temporal pattern with a fixed number of frames from a reset (2x2:
# four frames fill every pixel), every output.
SPEC = {
    "samples": 11,
    "seed": 11,
    "resolution": [64, 36],
    "preset": "medium",
    "frames": 4,
    "settings": {"temporal_pattern": 2, "erosion": {"uniform": [0.3, 0.8]}},
    "camera": {"altitude": {"uniform": [300, 1200]}, "pitch": {"uniform": [0, 20]}},
    "weather": [
        {"kind": "generated", "map_size": 256},
        {"kind": "uniform", "map_size": 256, "coverage": {"uniform": [0.3, 0.9]}},
        {"kind": "metar", "map_size": 256, "pick": "cycle",
         "reports": ["EGLL 151250Z 24012KT 9999 FEW012 SCT025 BKN040 12/08 Q1012", "KJFK 011851Z 31015KT 10SM BKN030 M01/M06 A3012"]},
    ],
    "outputs": ["exr", "png", "mask", "sky"],
    # The last sample puts a second layer inside the first (1500..4000 m): the library refuses it.
    "overrides": {"10": {"settings": {"layer2_bottom_m": 2000, "layer2_top_m": 3000, "layer2_coverage": 1}}},
}
GOOD = 10  # samples 0..9 render; sample 10 fails


@pytest.fixture(scope="module")
def cluster():
    """A local Ray of 2 CPUs for this module; runs in this process join it, subprocesses
    get its address."""
    ray.init(num_cpus=2, include_dashboard=False, logging_level="ERROR", log_to_driver=False)
    yield ray.get_runtime_context().gcs_address
    ray.shutdown()


def write_spec(folder, spec):
    path = folder / "spec.json"
    path.write_text(json.dumps(spec))
    return path


def sample_files(out):
    """Every file of the samples (the .json records too), relative to `out`."""
    return sorted(str(p.relative_to(out)) for p in (out / "samples").rglob("*") if p.is_file())


def read_png(path):
    """The pixels of a PNG written by cloudsky.dataset (8-bit grey or RGB, filter 0)."""
    data = path.read_bytes()
    width, height, depth, colour = struct.unpack(">IIBB", data[16:26])
    assert depth == 8 and colour in (0, 2)
    pos, idat = 8, b""
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        if kind == b"IDAT":
            idat += data[pos + 8:pos + 8 + n]
        pos += 12 + n
    raw = np.frombuffer(zlib.decompress(idat), np.uint8).reshape(height, -1)
    assert (raw[:, 0] == 0).all()
    channels = 1 if colour == 0 else 3
    return raw[:, 1:].reshape(height, width, channels).squeeze()


@pytest.fixture(scope="module")
def reference(cluster, tmp_path_factory):
    """The spec rendered by one worker, uninterrupted: (folder, exit status, its messages)."""
    folder = tmp_path_factory.mktemp("one_worker")
    stream = io.StringIO()
    code = dataset.run(write_spec(folder, SPEC), folder / "out", workers=1, stream=stream)
    return folder / "out", code, stream.getvalue()


def test_a_failing_sample_is_reported_by_index(reference):
    out, code, messages = reference
    assert code == 1, messages
    assert f"{GOOD} rendered, 0 already there, 1 failed" in messages
    assert ("sample 10 failed after 3 tries: OutOfRangeError: settings: cloud layer 1 (1500..4000 m) overlaps "
            "layer 2") in messages
    assert "failed samples: 10 " in messages
    failures = json.loads((out / "failures.json").read_text())
    assert [f["sample"] for f in failures] == [10] and failures[0]["attempts"] == 3
    assert "overlaps layer 2" in failures[0]["error"]
    assert not list(out.glob("samples/*/00000010*"))


def test_the_command_exits_non_zero_naming_the_failed_sample(reference, capsys):
    """The console script's main on the finished folder: only sample 10 is left, and it fails
    again (on the module's cluster)."""
    out = reference[0]
    code = cli.main(["render", str(out.parent / "spec.json"), str(out), "--retries", "0"])
    err = capsys.readouterr().err
    assert code == 1, err
    assert f"0 rendered, {GOOD} already there, 1 failed" in err and "failed samples: 10 " in err


def test_two_workers_killed_midway_and_resumed_give_every_sample_bit_identical_to_one(cluster, reference, tmp_path):
    reference = reference[0]
    spec_path = write_spec(tmp_path, SPEC)
    out = tmp_path / "out"
    driver = subprocess.Popen(
        [sys.executable, "-m", "cloudsky.dataset.cli", "render", str(spec_path), str(out), "--workers", "2",
         "--address", cluster],
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
    )
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and driver.poll() is None and len(list(out.glob("samples/*/*.json"))) < 2:
        time.sleep(0.005)
    driver.send_signal(signal.SIGKILL)
    driver.wait()
    # Its workers finish the samples they hold (at most 2 each) until Ray ends them with
    # their driver; then their CPUs are free again.
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and ray.available_resources().get("CPU", 0) < 2:
        time.sleep(0.05)
    finished = sorted(out.glob("samples/*/*.json"))
    assert 2 <= len(finished) < GOOD, f"the run was not stopped midway ({len(finished)} of {GOOD} samples)"
    assert not (out / "manifest.parquet").exists()
    # A finished sample's image cut short, as by a full disk: it must be rendered again.
    damaged = finished[0].with_suffix(".png")
    damaged.write_bytes(damaged.read_bytes()[:100])
    kept = finished[1]
    kept_time = kept.stat().st_mtime_ns
    stream = io.StringIO()
    assert dataset.run(spec_path, out, workers=2, stream=stream) == 1, stream.getvalue()
    assert f"{GOOD - len(finished) + 1} rendered, {len(finished) - 1} already there, 1 failed" in stream.getvalue()
    assert kept.stat().st_mtime_ns == kept_time
    # Every sample: rendered by one of two workers (of the killed run or the resumed one), in
    # another order than the reference's one worker, on a renderer reused from other samples.
    files = sample_files(out)
    assert files == sample_files(reference) and len(files) == GOOD * 5  # exr, png, mask, sky, record
    for name in files:
        if name.endswith(".json"):
            mine, theirs = json.loads((out / name).read_text()), json.loads((reference / name).read_text())
            for key in ("params", "labels", "settings", "files"):
                assert mine[key] == theirs[key], (name, key)
        else:
            assert (out / name).read_bytes() == (reference / name).read_bytes(), name
    # ...and the samples are not all alike.
    colour = [n for n in files if n.endswith(".png") and "_" not in pathlib.Path(n).name]
    assert len({(out / n).read_bytes() for n in colour}) == GOOD
    assert pq.read_table(out / "manifest.parquet").num_rows == GOOD


def test_manifest_rows_are_the_files_on_disk(reference):
    out = reference[0]
    rows = pq.read_table(out / "manifest.parquet").to_pylist()
    assert [r["sample"] for r in rows] == list(range(GOOD))
    on_disk = {n for n in sample_files(out) if not n.endswith(".json")}
    assert {r[k] for r in rows for k in ("exr", "png", "mask", "sky")} == on_disk
    kinds = {r["weather_kind"] for r in rows}
    assert kinds <= {"generated", "uniform", "metar"} and len(kinds) >= 2
    for r in rows:
        assert (r["width"], r["height"]) == (64, 36)
        assert r["device"] and r["setting_temporal_pattern"] == 2 and r["setting_jitter"] == 1
        assert 0.3 <= r["setting_erosion"] <= 0.8
        assert 0.0 <= r["sun_transmittance"] <= 1.0
        mask = read_png(out / r["mask"])
        assert mask.shape == (36, 64) and set(np.unique(mask)) <= {0, 255}
        assert r["cloud_fraction"] == pytest.approx((mask == 255).mean(), abs=1e-12)  # the label is the mask's
        assert read_png(out / r["png"]).shape == (36, 64, 3)
        assert read_png(out / r["sky"]).shape == (36, 64, 3)
        if r["weather_kind"] == "metar":
            assert r["weather_report"] in SPEC["weather"][2]["reports"]


def test_a_sample_equals_a_bare_render_of_its_parameters(reference):
    """The EXR of a sample (rendered on a reused renderer, after other samples) holds what a
    fresh Renderer renders for its parameters; its sky-only channels have no cloud."""
    OpenEXR = pytest.importorskip("OpenEXR", reason="the OpenEXR Python module is not installed")
    from cloudsky import _settings
    from cloudsky.dataset._render import generated_map, metar_map, uniform_map

    out = reference[0]
    index = 5
    p = dataset.sample_params(dataset.check_spec(SPEC), index)
    w = p["weather"]
    settings = {"jitter": "off", **p["settings"]}
    if w["kind"] == "metar":
        s = _settings.build(p["preset"], settings, "test")
        texels, _ = metar_map(w["report"], w["map_seed"], s, w["map_size"])
        settings = {k: v for k, v in _settings.to_dict(s).items() if k != "preset"}
    else:
        texels = generated_map(w) if w["kind"] == "generated" else uniform_map(w)
    with cloudsky.Renderer(64, 36, p["preset"], settings, frames_in_flight=1, weather_map_size=w["map_size"]) as r:
        r.update_weather(texels)
        image = r.render(camera=p["camera"], yaw=p["heading"], pitch=p["pitch"], fov=p["fov"], sun=p["sun"],
                         time=p["time"], frames=p["frames"], fps=p["fps"], reset_history=True)
    channels = OpenEXR.File(str(out / (dataset.sample_stem(index) + ".exr"))).channels()
    np.testing.assert_array_equal(channels["RGB"].pixels, image[..., :3])
    np.testing.assert_array_equal(channels["cloud.A"].pixels, image[..., 3])
    depth = channels["Z"].pixels
    opacity = image[..., 3]
    # The depth: the cloud's distance where there is cloud, +inf where there is none. With a
    # temporal pattern it comes from a frame of its own (every pixel marched), so the two
    # disagree a little at cloud edges.
    assert (opacity > 0.5).sum() > 50 and (opacity == 0).sum() > 50
    assert np.isfinite(depth[opacity > 0.5]).all() and (depth[opacity > 0.5] > 100).all()
    assert np.isinf(depth[opacity == 0]).mean() > 0.9
    sky = channels["sky"].pixels
    assert sky.shape == (36, 64, 3) and np.isfinite(sky).all() and not np.array_equal(sky, image[..., :3])


@pytest.mark.parametrize(
    "change, field",
    [
        ({"samples": 0}, "samples"),
        ({"camera": {"altitude": {"uniform": [900, 100]}}}, "camera.altitude.uniform"),
        ({"camera": {"heigth": 5}}, "camera.heigth"),
        ({"settings": {"coverag": 0.5}}, "settings.coverag"),
        ({"settings": {"coverage": {"uniform": [0.5, 9.0]}}}, "settings.coverage.uniform[1]"),
        ({"settings": {"jitter": "on"}}, "settings.jitter"),
        ({"weather": [{"kind": "generated"}, {"kind": "metar"}]}, "weather[1].reports"),
        ({"weather": {"kind": "uniform", "map_size": 300}}, "weather[0].map_size"),
        ({"outputs": ["png", "jpeg"]}, "outputs[1]"),
        ({"resolution": {"choice": [[64, 36], [64, 0]]}}, "resolution.choice[1][1]"),
        ({"overrides": {"7": {"time": 1}}}, "overrides.7"),
        ({"sun": {"latitude": 10, "day_of_year": 3}}, "sun.utc_hour"),
    ],
)
def test_a_bad_spec_is_refused_naming_the_field(change, field):
    with pytest.raises(dataset.SpecError) as e:
        dataset.check_spec({"samples": 3, **change})
    assert e.value.field == field and str(e.value).startswith(field + ": ")


def test_the_command_refuses_a_bad_spec_before_starting_ray(tmp_path):
    spec = write_spec(tmp_path, {"samples": 3, "settings": {"erosion": "lots"}})
    run = subprocess.run([sys.executable, "-m", "cloudsky.dataset.cli", "render", str(spec), str(tmp_path / "out")],
                         capture_output=True, text=True, timeout=60)
    assert run.returncode == 2
    assert "settings.erosion: a number or a distribution" in run.stderr
    assert not (tmp_path / "out").exists()


def test_another_spec_is_refused_in_a_used_folder(reference, tmp_path):
    spec = write_spec(tmp_path, {**SPEC, "seed": 12})
    with pytest.raises(dataset.DatasetError, match="another spec"):
        dataset.run(spec, reference[0], stream=io.StringIO())


def test_sample_parameters_depend_on_the_spec_and_index_alone():
    spec = dataset.check_spec(SPEC)
    assert dataset.sample_params(spec, 4) == dataset.sample_params(dataset.check_spec(json.loads(json.dumps(SPEC))), 4)
    assert dataset.sample_params(spec, 4) != dataset.sample_params(spec, 3)
    other = dataset.check_spec({**SPEC, "seed": 12})
    assert dataset.sample_params(other, 4)["camera"] != dataset.sample_params(spec, 4)["camera"]


def test_sun_from_date_time_and_place():
    # London (51.5 N), the June solstice at 12:00 UTC: the sun near the meridian, due south,
    # 90 - 51.5 + 23.44 = 61.9 degrees up; the equator at the March equinox at 06:00 UTC,
    # longitude 0: rising in the east.
    azimuth, elevation = sun_from_place(51.5, 0.0, 172, 12.0)
    assert abs(azimuth - 180.0) < 2.0 and abs(elevation - 61.9) < 0.5
    azimuth, elevation = sun_from_place(0.0, 0.0, 80, 6.0)
    assert abs(azimuth - 90.0) < 2.0 and abs(elevation) < 3.0
