"""Rendering one sample with a reused Renderer: the weather map, the frames, the depth and
the sky-only image, the labels, the files. No Ray here: a worker (an actor of _run.py)
holds one SampleRenderer, and so can a plain loop.

What a sample renders depends on its parameters alone, whatever the renderer drew before:
every sample replaces all the settings (set_preset), the whole weather map and the drift,
and starts its frames from a reset history, on a renderer with one frame in flight (so
whether a frame finds the history usable never depends on GPU progress) and no jitter
(whose noise follows the absolute frame index).
"""

from __future__ import annotations

import ctypes
import json
import math
import os
import pathlib
import time
from typing import Any, Dict, Mapping, Optional, Tuple

import numpy as np

from .. import _native as N
from .. import _settings
from .._errors import error_for
from .._renderer import Renderer
from . import _files
from ._spec import BASE_SETTINGS

# csk_debug_output values (cloudsky.h)
DEBUG_OUTPUT_NONE = 1
DEBUG_OUTPUT_CLOUD_DISTANCE = 4
SKY_ONLY = {"coverage": 0.0, "layer2_coverage": 0.0, "layer3_coverage": 0.0, "layer4_coverage": 0.0, "cirrus_coverage": 0.0}


def sample_stem(index: int) -> str:
    """Sample i's files, relative to the dataset folder: samples/<i // 1000>/<i>."""
    return f"samples/{index // 1000:05d}/{index:08d}"


# ---- weather ------------------------------------------------------------------------------
def generated_map(w: Mapping[str, Any]) -> np.ndarray:
    """A (size, size, 4) uint8 weather map from smooth periodic noise (white noise filtered in
    Fourier space, so it tiles like the world): R coverage around w["coverage"] with
    w["coverage_variation"] (features about w["scale"] texels), B cloud type around w["type"].
    A function of w alone (its map_seed)."""
    size = w["map_size"]
    rng = np.random.Generator(np.random.PCG64(w["map_seed"]))
    # |k| on the half spectrum of a real field (rfft2's grid), in cycles per texel.
    k = np.hypot(np.fft.fftfreq(size)[:, None], np.fft.rfftfreq(size)[None, :])

    def smooth(scale: float) -> np.ndarray:
        spectrum = np.fft.rfft2(rng.standard_normal((size, size))) * np.exp(-((k * size / scale) ** 2))
        field = np.fft.irfft2(spectrum, s=(size, size))
        return (field - field.mean()) / (field.std() + 1e-12)

    texels = np.zeros((size, size, 4), np.uint8)
    coverage = np.clip(w["coverage"] + w["coverage_variation"] * smooth(w["scale"]), 0.0, 1.0)
    kind = np.clip(w["type"] + w["type_variation"] * smooth(w["scale"] / 3.0), 0.0, 1.0)
    texels[..., 0] = np.rint(coverage * 255.0)
    texels[..., 2] = np.rint(kind * 255.0)
    texels[..., 3] = 255
    return texels


def uniform_map(w: Mapping[str, Any]) -> np.ndarray:
    texels = np.zeros((w["map_size"], w["map_size"], 4), np.uint8)
    texels[..., 0] = int(round(w["coverage"] * 255.0))
    texels[..., 2] = int(round(w["type"] * 255.0))
    texels[..., 3] = 255
    return texels


_METAR_BYTES = int(N.pyhost_struct_size(b"csk_metar_weather"))


def metar_map(report: str, seed: int, settings: N.csk_settings, map_size: int) -> Tuple[np.ndarray, str]:
    """csk_metar_parse then csk_metar_apply: writes the report's fields into `settings` and
    returns its (map_size, map_size, 4) uint8 map and the parser's warnings."""
    weather = ctypes.create_string_buffer(_METAR_BYTES)
    message = ctypes.c_char_p()
    r = N.csk_metar_parse(report.encode(), weather, ctypes.byref(message))
    if r != N.CSK_SUCCESS:
        raise error_for(r, f"METAR {report!r}: {(message.value or b'').decode(errors='replace')}")
    warnings = (message.value or b"").decode(errors="replace")
    texels = np.zeros((map_size, map_size, 4), np.uint8)
    r = N.csk_metar_apply(weather, seed, ctypes.byref(settings), texels.ctypes.data, texels.nbytes, map_size,
                          ctypes.byref(message))
    if r != N.CSK_SUCCESS:
        raise error_for(r, f"METAR {report!r}: csk_metar_apply: {(message.value or b'').decode(errors='replace')}")
    return texels, warnings


# ---- labels ---------------------------------------------------------------------------------
def direction(azimuth_deg: float, elevation_deg: float) -> np.ndarray:
    """Unit vector of an azimuth (from -Z toward +X) and elevation (host/camera.h)."""
    a, e = math.radians(azimuth_deg), math.radians(elevation_deg)
    return np.array([math.sin(a) * math.cos(e), math.sin(e), -math.cos(a) * math.cos(e)])


def sun_pixel(p: Mapping[str, Any]) -> Optional[Tuple[float, float]]:
    """Where the sun's centre is in the image, (x, y) in pixels from the top left, or None
    when it is outside the frame (pinhole camera, vertical fov, no roll)."""
    width, height = p["resolution"]
    forward = direction(p["heading"], p["pitch"])
    right = np.cross(forward, [0.0, 1.0, 0.0])
    norm = np.linalg.norm(right)
    if norm < 1e-9:
        return None
    right /= norm
    up = np.cross(right, forward)
    s = direction(*p["sun"])
    depth = float(s @ forward)
    if depth <= 0.0:
        return None
    t = math.tan(math.radians(p["fov"]) / 2.0)
    x_ndc = float(s @ right) / depth / (t * width / height)
    y_ndc = float(s @ up) / depth / t
    if abs(x_ndc) > 1.0 or abs(y_ndc) > 1.0:
        return None
    return (x_ndc + 1.0) / 2.0 * width, (1.0 - y_ndc) / 2.0 * height


def sun_transmittance(settings: N.csk_settings, p: Mapping[str, Any], texels: np.ndarray, drift: float) -> float:
    """The sun's transmittance through the clouds from the camera: the CPU reference's whole
    sun line (csk_reference_sun_transmittance) under the sample's own weather map."""
    out = ctypes.c_float(0.0)
    error = ctypes.create_string_buffer(1024)
    r = N.pyhost_sun_transmittance(
        ctypes.byref(settings), (ctypes.c_double * 3)(*p["camera"]), p["heading"], p["pitch"], p["fov"],
        p["sun"][0], p["sun"][1], p["time"], texels.shape[0], texels.ctypes.data, drift, 1, ctypes.byref(out),
        error, len(error),
    )
    if r != N.CSK_SUCCESS:
        raise error_for(r, f"sun visibility: {error.value.decode(errors='replace')}")
    return float(out.value)


# ---- one sample -------------------------------------------------------------------------------
class SampleRenderer:
    """Renders samples on renderers it keeps: one per (width, height, weather map size),
    made on first use and reused for every later sample of that shape (the device, context
    and noise are made once)."""

    def __init__(self, device: Optional[str] = None) -> None:
        self._device = device
        self._renderers: Dict[Tuple[int, int, int], Renderer] = {}

    def close(self) -> None:
        for r in self._renderers.values():
            r.close()
        self._renderers.clear()

    def renderer(self, width: int, height: int, map_size: int) -> Renderer:
        key = (width, height, map_size)
        if key not in self._renderers:
            # Staging for one whole map per frame (the default stops at 16 MiB: a 2048^2 map).
            self._renderers[key] = Renderer(width, height, "medium", BASE_SETTINGS, frames_in_flight=1,
                                            device=self._device, weather_map_size=map_size,
                                            staging_bytes_per_frame=4 * map_size * map_size)
        return self._renderers[key]

    def render(self, p: Mapping[str, Any], outputs, mask_threshold: float) -> Dict[str, Any]:
        """Renders sample `p` (_spec.sample's parameters): the images by name ("color" linear
        RGB, "opacity", "depth" (with "exr"), "sky" (with "sky")), the labels and the
        effective settings."""
        width, height = p["resolution"]
        w = p["weather"]
        settings = _settings.build(p["preset"], {**BASE_SETTINGS, **p["settings"]}, "settings")
        warnings = ""
        if w["kind"] == "metar":
            texels, warnings = metar_map(w["report"], w["map_seed"], settings, w["map_size"])
            settings = _settings.validated(settings, f"settings after METAR {w['report']!r}")
        elif w["kind"] == "generated":
            texels = generated_map(w)
        else:
            texels = uniform_map(w)
        values = _settings.to_dict(settings)
        values.pop("preset", None)
        r = self.renderer(width, height, w["map_size"])
        # With every pixel marched each frame (temporal_pattern 1) and one frame, the cloud
        # distance output gives the same colour and opacity as the plain frame, and its depth:
        # one render. Otherwise the depth is a frame of its own after the sample's frames.
        one_pass = "exr" in outputs and values["temporal_pattern"] == 1 and p["frames"] == 1
        debug = DEBUG_OUTPUT_CLOUD_DISTANCE if one_pass else DEBUG_OUTPUT_NONE
        r.set_preset(p["preset"], **{**values, "debug_output": debug})
        r.set_weather_drift(p["weather_drift"])
        r.update_weather(texels)
        view = dict(camera=p["camera"], yaw=p["heading"], pitch=p["pitch"], fov=p["fov"], sun=p["sun"], time=p["time"])
        effective = r.settings()
        effective["debug_output"] = values["debug_output"]
        image, cloud = r.render(**view, frames=p["frames"], fps=p["fps"], reset_history=True, return_cloud=True)
        out: Dict[str, Any] = {"color": image[..., :3]}
        if one_pass:
            out["opacity"], out["depth"] = cloud[..., 1].copy(), cloud[..., 0].copy()
        else:
            out["opacity"] = image[..., 3].copy()
            if "exr" in outputs:
                r.set(debug_output=DEBUG_OUTPUT_CLOUD_DISTANCE)
                _, cloud = r.render(**view, frames=1, reset_history=True, return_cloud=True)
                out["depth"] = cloud[..., 0].copy()
        if "sky" in outputs:
            r.set(debug_output=DEBUG_OUTPUT_NONE, **SKY_ONLY)
            out["sky"] = r.render(**view, frames=1, reset_history=True)[..., :3]
        opacity = out["opacity"]
        transmittance = sun_transmittance(settings, p, texels, p["weather_drift"])
        at = sun_pixel(p)
        labels = {
            "cloud_fraction": float((opacity > mask_threshold).mean()),
            "mean_opacity": float(opacity.mean()),
            "sun_transmittance": transmittance,
            "sun_visible": bool(transmittance > 0.5 and p["sun"][1] > 0.0),
            "sun_in_view": at is not None,
            "sun_x": at[0] if at else None,
            "sun_y": at[1] if at else None,
            "metar_warnings": warnings,
        }
        return {"images": out, "labels": labels, "settings": effective, "device": r.device_name}

    def render_to_files(self, p: Mapping[str, Any], folder: pathlib.Path, outputs, mask_threshold: float) -> Dict[str, Any]:
        """Renders sample `p` and writes its files under `folder` (sample_stem), the record
        last: <stem>.json, the sample's parameters, labels and each file's size and CRC-32.
        Returns the record."""
        start = time.perf_counter()
        result = self.render(p, outputs, mask_threshold)
        render_s = time.perf_counter() - start
        images = result["images"]
        stem = sample_stem(p["sample"])
        base = folder / stem
        base.parent.mkdir(parents=True, exist_ok=True)
        files: Dict[str, Dict[str, Any]] = {}

        def put(kind: str, suffix: str, data: bytes) -> None:
            info = _files.write(base.with_name(base.name + suffix), data)
            files[kind] = {"path": stem + suffix, **info}

        if "exr" in outputs:
            depth = np.where(images["depth"] > 0.0, images["depth"], np.float32(np.inf)).astype(np.float32)
            channels = {"R": images["color"][..., 0], "G": images["color"][..., 1], "B": images["color"][..., 2],
                        "cloud.A": images["opacity"], "Z": depth}
            if "sky" in outputs:
                channels.update({"sky.R": images["sky"][..., 0], "sky.G": images["sky"][..., 1],
                                 "sky.B": images["sky"][..., 2]})
            put("exr", ".exr", _files.exr_bytes(channels))
        if "png" in outputs:
            put("png", ".png", _files.png_bytes(_files.tone_map(images["color"])))
        if "mask" in outputs:
            put("mask", "_mask.png", _files.png_bytes(np.where(images["opacity"] > mask_threshold, 255, 0).astype(np.uint8)))
        if "sky" in outputs:
            put("sky", "_sky.png", _files.png_bytes(_files.tone_map(images["sky"])))
        record = {
            "sample": p["sample"],
            "params": dict(p),
            "labels": result["labels"],
            "settings": result["settings"],
            "device": result["device"],
            "render_s": render_s,
            "host": os.uname().nodename,
            "files": files,
        }
        _files.write(base.with_name(base.name + ".json"), json.dumps(record, sort_keys=True).encode())
        return record
