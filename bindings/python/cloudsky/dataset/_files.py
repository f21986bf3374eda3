"""The dataset's files: an uncompressed OpenEXR writer, a PNG writer (zlib only), the
tone mapping, and the checks that a file written earlier is whole.

Every file is written to ``<path>.<pid>.partial`` and renamed into place, so a run that is
killed leaves either the whole file or none under its name (and perhaps a .partial file,
safe to delete); the checks below guard against
what renaming cannot (a copy cut short, a disk that filled up, a file edited by hand).
"""

from __future__ import annotations

import os
import pathlib
import struct
import zlib
from typing import Dict, Mapping, Union

import numpy as np

PathLike = Union[str, "os.PathLike[str]"]

_PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
_PNG_IEND = b"\x00\x00\x00\x00IEND\xaeB`\x82"
_EXR_MAGIC = b"\x76\x2f\x31\x01"


def tone_map(rgb: np.ndarray, exposure: float = 1.0) -> np.ndarray:
    """Linear HDR RGB -> 8-bit sRGB, as cloudsky-sim's PNG and examples/pngio.py: the ACES
    filmic fit (Narkowicz 2015), then the sRGB transfer function."""
    x = np.maximum(rgb.astype(np.float64) * exposure, 0.0)
    mapped = np.clip((x * (2.51 * x + 0.03)) / (x * (2.43 * x + 0.59) + 0.14), 0.0, 1.0)
    srgb = np.where(mapped <= 0.0031308, 12.92 * mapped, 1.055 * np.power(mapped, 1.0 / 2.4) - 0.055)
    return np.rint(srgb * 255.0).astype(np.uint8)


def _replace(path: pathlib.Path, data: bytes) -> None:
    # The process id keeps two writers of one sample (a killed run's worker still finishing
    # while the next run renders it again) off each other's file.
    partial = path.with_name(f"{path.name}.{os.getpid()}.partial")
    with open(partial, "wb") as f:
        f.write(data)
    os.replace(partial, path)


def png_bytes(pixels: np.ndarray) -> bytes:
    """An 8-bit (height, width) grey or (height, width, 3) RGB array as PNG bytes (filter 0,
    zlib level 6: the same array gives the same bytes)."""
    pixels = np.ascontiguousarray(pixels, np.uint8)
    height, width = pixels.shape[:2]
    colour_type = 0 if pixels.ndim == 2 else 2
    rows = pixels.reshape(height, -1)
    raw = np.zeros((height, rows.shape[1] + 1), np.uint8)  # a 0 filter byte before each row
    raw[:, 1:] = rows

    def chunk(kind: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)

    header = struct.pack(">IIBBBBB", width, height, 8, colour_type, 0, 0, 0)
    return (
        _PNG_SIGNATURE
        + chunk(b"IHDR", header)
        + chunk(b"IDAT", zlib.compress(raw.tobytes(), 6))
        + chunk(b"IEND", b"")
    )


def exr_bytes(channels: Mapping[str, np.ndarray]) -> bytes:
    """Scanline OpenEXR bytes, uncompressed, every channel 32-bit float: `channels` maps a
    name ("R", "cloud.A"...) to a (height, width) array, all of one shape. Channels are
    stored in name order, as the format requires."""
    names = sorted(channels)
    planes = [np.ascontiguousarray(channels[n], np.float32) for n in names]
    height, width = planes[0].shape
    if any(p.shape != (height, width) for p in planes):
        raise ValueError("exr_bytes: channels of different shapes")

    def attribute(name: str, kind: str, value: bytes) -> bytes:
        return name.encode() + b"\0" + kind.encode() + b"\0" + struct.pack("<i", len(value)) + value

    chlist = b"".join(n.encode() + b"\0" + struct.pack("<iB3xii", 2, 0, 1, 1) for n in names) + b"\0"
    window = struct.pack("<iiii", 0, 0, width - 1, height - 1)
    header = (
        _EXR_MAGIC
        + struct.pack("<I", 2)
        + attribute("channels", "chlist", chlist)
        + attribute("compression", "compression", b"\0")
        + attribute("dataWindow", "box2i", window)
        + attribute("displayWindow", "box2i", window)
        + attribute("lineOrder", "lineOrder", b"\0")
        + attribute("pixelAspectRatio", "float", struct.pack("<f", 1.0))
        + attribute("screenWindowCenter", "v2f", struct.pack("<ff", 0.0, 0.0))
        + attribute("screenWindowWidth", "float", struct.pack("<f", 1.0))
        + b"\0"
    )
    line_bytes = 4 * width * len(names)
    first = len(header) + 8 * height
    offsets = np.arange(height, dtype="<u8") * (8 + line_bytes) + first
    # Each scanline: its y, its byte count, then each channel's row.
    body = np.empty((height, 8 + line_bytes), np.uint8)
    body[:, :4] = np.arange(height, dtype="<i4").view(np.uint8).reshape(height, 4)
    body[:, 4:8] = np.frombuffer(struct.pack("<i", line_bytes), np.uint8)
    stacked = np.stack(planes, axis=1).astype("<f4")  # (height, channels, width)
    body[:, 8:] = stacked.view(np.uint8).reshape(height, line_bytes)
    return header + offsets.tobytes() + body.tobytes()


def write(path: pathlib.Path, data: bytes) -> Dict[str, int]:
    """Writes `data` to `path` (through path.partial and a rename); returns its size and
    CRC-32, what :func:`intact` checks later."""
    _replace(path, data)
    return {"bytes": len(data), "crc32": zlib.crc32(data) & 0xFFFFFFFF}


def intact(path: pathlib.Path, expected: Mapping[str, int]) -> bool:
    """True when `path` holds what :func:`write` wrote: the size and CRC-32 it recorded, and
    the format's own frame (a PNG's signature and IEND chunk, an EXR's magic number)."""
    try:
        data = path.read_bytes()
    except OSError:
        return False
    if len(data) != expected.get("bytes") or (zlib.crc32(data) & 0xFFFFFFFF) != expected.get("crc32"):
        return False
    if path.suffix == ".png":
        return data.startswith(_PNG_SIGNATURE) and data.endswith(_PNG_IEND)
    if path.suffix == ".exr":
        return data.startswith(_EXR_MAGIC)
    return True
