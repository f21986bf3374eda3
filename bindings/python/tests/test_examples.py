"""The README's examples run (tiny sizes) and write valid PNGs."""

import json
import pathlib
import struct
import subprocess
import sys

EXAMPLES = pathlib.Path(__file__).resolve().parents[1] / "examples"


def png_size(path):
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and data[12:16] == b"IHDR", path
    return struct.unpack(">II", data[16:24])


def run(script, *args):
    subprocess.run([sys.executable, str(EXAMPLES / script), *args], check=True, capture_output=True, cwd=EXAMPLES)


def test_flight_to_png(tmp_path):
    run("flight.py", str(tmp_path), "--frames", "4", "--size", "32x18")
    frames = sorted(tmp_path.glob("frame_*.png"))
    assert len(frames) == 4 and all(png_size(f) == (32, 18) for f in frames)


def test_labelled_dataset(tmp_path):
    run("dataset.py", str(tmp_path), "--count", "2", "--size", "32x18")
    for i in range(2):
        assert png_size(tmp_path / f"{i:05d}_image.png") == (32, 18)
        assert png_size(tmp_path / f"{i:05d}_mask.png") == (32, 18)
        assert (tmp_path / f"{i:05d}.npz").is_file()
    labels = [json.loads(line) for line in (tmp_path / "labels.jsonl").read_text().splitlines()]
    assert [label["sample"] for label in labels] == ["00000", "00001"]
    assert 0.0 <= labels[0]["cloud_fraction"] <= 1.0
