"""A dataset run on Ray: actors that each keep one SampleRenderer, resume, retries,
progress, the manifest."""

from __future__ import annotations

import collections
import importlib.util
import json
import math
import os
import pathlib
import sys
import time
from typing import Any, Dict, List, Mapping, Optional, TextIO

from . import _files
from ._render import sample_stem
from ._spec import digest, load

IN_FLIGHT_PER_WORKER = 2  # a worker's next sample waits in its queue while it renders one


class DatasetError(RuntimeError):
    """The run cannot start (a folder that holds another spec's samples, no Ray...)."""


# ---- what is on disk --------------------------------------------------------------------------
def finished_record(out: pathlib.Path, index: int, outputs) -> Optional[Dict[str, Any]]:
    """Sample `index`'s record when the sample is complete: its record parses, names a file
    for every output of the spec, and each file is intact (size, CRC-32, format frame).
    None otherwise (never rendered, cut short, damaged): it is rendered again."""
    path = out / (sample_stem(index) + ".json")
    try:
        record = json.loads(path.read_bytes())
    except (OSError, ValueError):
        return None
    files = record.get("files") if isinstance(record, dict) else None
    if not isinstance(files, dict) or record.get("sample") != index or set(files) != set(outputs):
        return None
    for info in files.values():
        if not isinstance(info, dict) or not _files.intact(out / str(info.get("path")), info):
            return None
    return record


def manifest_row(record: Mapping[str, Any]) -> Dict[str, Any]:
    """One manifest row: the sample's parameters, labels, effective settings (setting_*),
    device and file paths (relative to the dataset folder)."""
    p = record["params"]
    w = p["weather"]
    row: Dict[str, Any] = {
        "sample": int(record["sample"]),
        "width": int(p["resolution"][0]),
        "height": int(p["resolution"][1]),
        "preset": p["preset"],
        "frames": int(p["frames"]),
        "fps": float(p["fps"]),
        "camera_x": float(p["camera"][0]),
        "camera_y": float(p["camera"][1]),
        "camera_z": float(p["camera"][2]),
        "heading": float(p["heading"]),
        "pitch": float(p["pitch"]),
        "fov": float(p["fov"]),
        "sun_azimuth": float(p["sun"][0]),
        "sun_elevation": float(p["sun"][1]),
        "time": float(p["time"]),
        "weather_kind": w["kind"],
        "weather_map_size": int(w["map_size"]),
        "weather_map_seed": int(w["map_seed"]),
        "weather_report": w.get("report"),
        "weather_drift": float(p["weather_drift"]),
    }
    for key in ("coverage", "coverage_variation", "scale", "type", "type_variation"):
        row[f"weather_{key}"] = float(w[key]) if key in w else None
    place = p.get("sun_place") or {}
    for key in ("latitude", "longitude", "day_of_year", "utc_hour"):
        row[f"sun_{key}"] = float(place[key]) if key in place else None
    labels = record["labels"]
    for key in ("cloud_fraction", "mean_opacity", "sun_transmittance"):
        row[key] = float(labels[key])
    row["sun_visible"] = bool(labels["sun_visible"])
    row["sun_in_view"] = bool(labels["sun_in_view"])
    row["sun_x"] = None if labels["sun_x"] is None else float(labels["sun_x"])
    row["sun_y"] = None if labels["sun_y"] is None else float(labels["sun_y"])
    row["metar_warnings"] = labels.get("metar_warnings", "")
    for name, value in sorted(record["settings"].items()):
        row[f"setting_{name}"] = float(value)
    row["device"] = record["device"]
    row["host"] = record.get("host", "")
    row["render_s"] = float(record["render_s"])
    for kind in ("exr", "png", "mask", "sky"):
        row[kind] = record["files"][kind]["path"] if kind in record["files"] else None
    return row


def write_manifest(out: pathlib.Path, records: List[Mapping[str, Any]]) -> pathlib.Path:
    """manifest.parquet: one row per finished sample (manifest_row), by sample index."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    rows = [manifest_row(r) for r in sorted(records, key=lambda r: r["sample"])]
    path = out / "manifest.parquet"
    partial = out / "manifest.parquet.partial"
    if rows:
        table = pa.Table.from_pylist(rows)
    else:
        table = pa.table({"sample": pa.array([], pa.int64())})
    pq.write_table(table, partial)
    os.replace(partial, path)
    return path


# ---- progress -----------------------------------------------------------------------------
def _duration(seconds: float) -> str:
    if not math.isfinite(seconds):
        return "?"
    s = int(round(seconds))
    return f"{s // 3600}:{s // 60 % 60:02d}:{s % 60:02d}"


class Progress:
    """Prints "done/total, samples/s, time left" at most once a second, and each failure.
    The rate is counted from the first finished sample on, so that the workers' start (a
    renderer, the noise, the CPU reference's tables) does not hide it."""

    def __init__(self, total: int, skipped: int, stream: TextIO) -> None:
        self.total, self.skipped, self.stream = total, skipped, stream
        self.rendered = 0
        self.failed = 0
        self.start = time.monotonic()
        self.first: Optional[float] = None  # when the first sample of this run finished
        self.last = self.start
        self._last_print = -math.inf

    def finished(self) -> None:
        self.rendered += 1
        self.last = time.monotonic()
        if self.first is None:
            self.first = self.last

    def rate(self) -> float:
        """Samples per second from the first finished sample to the last (0 before two)."""
        if self.first is None or self.rendered < 2 or self.last <= self.first:
            return 0.0
        return (self.rendered - 1) / (self.last - self.first)

    def line(self) -> str:
        rate = self.rate()
        left = self.total - self.skipped - self.rendered - self.failed
        eta = left / rate if rate > 0 else (0.0 if left == 0 else math.inf)
        done = self.skipped + self.rendered
        return (f"cloudsky-dataset: {done}/{self.total} done ({self.skipped} already there), "
                f"{rate:.2f} samples/s, {_duration(eta)} left, {self.failed} failed")

    def update(self, force: bool = False) -> None:
        now = time.monotonic()
        if force or now - self._last_print >= 1.0:
            self._last_print = now
            print(self.line(), file=self.stream, flush=True)

    def say(self, text: str) -> None:
        print(f"cloudsky-dataset: {text}", file=self.stream, flush=True)


# ---- the run ------------------------------------------------------------------------------
def _error_text(e: BaseException) -> str:
    """"OutOfRangeError: settings: ..." for a sample's exception as Ray hands it back."""
    cause = getattr(e, "cause", None)
    if isinstance(cause, BaseException):
        e = cause
    lines = str(e).strip().splitlines()
    return f"{type(e).__name__}: {lines[-1]}" if lines else type(e).__name__


def _tries(n: int) -> str:
    return "1 try" if n == 1 else f"{n} tries"


def _claim(out: pathlib.Path, spec: Mapping[str, Any]) -> None:
    """The folder belongs to one spec: spec.json holds it; another spec is refused."""
    out.mkdir(parents=True, exist_ok=True)
    path = out / "spec.json"
    mine = digest(spec)
    if path.exists():
        try:
            theirs = json.loads(path.read_text()).get("digest")
        except (OSError, ValueError, AttributeError):
            theirs = None
        if theirs != mine:
            raise DatasetError(f"{out} holds the samples of another spec (its spec.json differs): "
                               "render into a new folder, or remove it")
        return
    _files.write(path, json.dumps({"digest": mine, "spec": spec}, indent=1, sort_keys=True).encode())


def run(
    spec_path: os.PathLike,
    out: os.PathLike,
    *,
    workers: Optional[int] = None,
    address: Optional[str] = None,
    retries: int = 2,  # tries after the first
    cpus_per_worker: float = 1.0,
    gpus_per_worker: float = 0.0,
    device: Optional[str] = None,
    stream: Optional[TextIO] = None,
) -> int:
    """Renders the spec at `spec_path` into the folder `out` with Ray; returns the exit
    status: 0 when every sample is finished, 1 when some failed (after `retries` more
    tries each), listed in out/failures.json. Raises SpecError for a bad spec and
    DatasetError when the run cannot start.

    `address`: a Ray cluster's ("ray://head:10001", "head:6379", "auto"); None starts a
    local Ray (or uses the one this process is already connected to). `workers`: actors,
    each with one renderer (default: the cluster's CPUs / cpus_per_worker, at most the
    samples to render). `gpus_per_worker`: Ray GPUs each actor reserves, so that they land
    on GPU nodes; the renderer takes the node's first discrete GPU (or the device whose name
    contains `device`), else lavapipe."""
    spec = load(pathlib.Path(spec_path))
    if importlib.util.find_spec("pyarrow") is None:  # the manifest's, checked before any sample is rendered
        raise DatasetError("pyarrow is not installed: pip install 'cloudsky[dataset]' (ray, pyarrow)")
    out = pathlib.Path(out).resolve()
    _claim(out, spec)
    total = spec["samples"]
    outputs = spec["outputs"]
    records: Dict[int, Dict[str, Any]] = {}
    todo: collections.deque = collections.deque()
    for i in range(total):
        record = finished_record(out, i, outputs)
        if record is None:
            todo.append(i)
        else:
            records[i] = record
    progress = Progress(total, len(records), sys.stderr if stream is None else stream)
    failures: Dict[int, Dict[str, Any]] = {}
    if todo:
        try:
            import ray
        except ImportError:
            raise DatasetError("Ray is not installed: pip install 'cloudsky[dataset]' (ray, pyarrow)") from None
        started = False
        if not ray.is_initialized():
            kwargs: Dict[str, Any] = {"include_dashboard": False, "logging_level": "ERROR", "log_to_driver": False}
            if address is None:
                # A local cluster big enough for the workers asked for.
                need = (workers or 0) * cpus_per_worker
                kwargs["num_cpus"] = max(os.cpu_count() or 1, int(math.ceil(need)))
            ray.init(address=address, **kwargs)
            started = True
        try:
            _render_all(ray, spec, out, todo, records, failures, progress, workers, retries, cpus_per_worker,
                        gpus_per_worker, device)
        finally:
            if started:
                ray.shutdown()
    manifest = write_manifest(out, list(records.values()))
    failures_path = out / "failures.json"
    if failures:
        _files.write(failures_path, json.dumps(sorted(failures.values(), key=lambda f: f["sample"]), indent=1).encode())
    elif failures_path.exists():
        failures_path.unlink()
    progress.update(force=True)
    elapsed = time.monotonic() - progress.start
    devices = sorted({r["device"] for r in records.values()})
    progress.say(
        f"{progress.rendered} rendered, {progress.skipped} already there, {len(failures)} failed, in {elapsed:.1f} s "
        f"({progress.rendered / elapsed if elapsed > 0 else 0.0:.2f} samples/s with the start, "
        f"{progress.rate():.2f} from the first finished sample on); manifest {manifest} "
        f"({len(records)} rows); devices: {'; '.join(devices) or 'none'}"
    )
    for f in sorted(failures.values(), key=lambda f: f["sample"]):
        progress.say(f"sample {f['sample']} failed after {_tries(f['attempts'])}: {f['error']}")
    if failures:
        progress.say(f"failed samples: {', '.join(str(i) for i in sorted(failures))} (listed in {failures_path})")
    return 1 if failures else 0


class _Worker:
    """One Ray actor: one SampleRenderer, reused for every sample it is given."""

    def __init__(self, spec: Mapping[str, Any], out: str, device: Optional[str]) -> None:
        from ._render import SampleRenderer

        self.spec = spec
        self.out = pathlib.Path(out)
        self.renderer = SampleRenderer(device)

    def render(self, index: int) -> Dict[str, Any]:
        from ._spec import sample

        # A sample's own failure comes back as text: the library's exceptions need not
        # survive pickling, and the run reports it by index either way.
        try:
            p = sample(self.spec, index)
            return self.renderer.render_to_files(p, self.out, self.spec["outputs"], self.spec["mask_threshold"])
        except Exception as e:  # noqa: BLE001 - every failure of a sample is reported, none ends the worker
            return {"sample": index, "error": _error_text(e)}


def _render_all(ray, spec, out, todo, records, failures, progress, workers, retries, cpus_per_worker,
                gpus_per_worker, device) -> None:
    if workers is None:
        cpus = ray.cluster_resources().get("CPU", 1.0)
        workers = max(1, int(cpus // max(cpus_per_worker, 1e-9)))
    workers = max(1, min(workers, len(todo)))
    Actor = ray.remote(num_cpus=cpus_per_worker, num_gpus=gpus_per_worker)(_Worker)
    spec_ref = dict(spec)
    actors = [Actor.remote(spec_ref, str(out), device) for _ in range(workers)]
    pending: Dict[Any, tuple] = {}  # object ref -> (index, actor slot)
    load = [0] * workers
    attempts: Dict[int, int] = collections.defaultdict(int)
    progress.say(f"{len(todo)} samples to render of {progress.total} ({progress.skipped} already there), "
                 f"{workers} workers")
    progress.update(force=True)

    def submit() -> None:
        for slot in range(workers):
            while load[slot] < IN_FLIGHT_PER_WORKER and todo:
                index = todo.popleft()
                pending[actors[slot].render.remote(index)] = (index, slot)
                load[slot] += 1

    def fail(index: int, error: str) -> None:
        attempts[index] += 1
        if attempts[index] <= retries:
            todo.appendleft(index)
        else:
            failures[index] = {"sample": index, "error": error, "attempts": attempts[index]}
            progress.failed += 1
            progress.say(f"sample {index} failed ({_tries(attempts[index])}): {error}")

    try:
        submit()
        while pending:
            ready, _ = ray.wait(list(pending), num_returns=1, timeout=1.0)
            for ref in ready:
                index, slot = pending.pop(ref)
                load[slot] -= 1
                try:
                    record = ray.get(ref)
                except ray.exceptions.RayActorError as e:
                    # The worker process died: a new one takes its place, its other samples go back.
                    fail(index, _error_text(e))
                    for other, (i, s) in list(pending.items()):
                        if s == slot:
                            del pending[other]
                            todo.appendleft(i)
                    load[slot] = 0
                    actors[slot] = Actor.remote(spec_ref, str(out), device)
                    continue
                except ray.exceptions.RayTaskError as e:
                    fail(index, _error_text(e))
                    continue
                if "error" in record:
                    fail(index, record["error"])
                    continue
                records[index] = record
                progress.finished()
            submit()
            progress.update()
    finally:
        for a in actors:
            ray.kill(a)
