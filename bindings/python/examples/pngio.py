"""A tiny PNG writer (zlib and struct only, no Pillow) and cloudsky-sim's tone mapping, for
the examples."""

import struct
import zlib

import numpy as np


def tone_map(rgb: np.ndarray, exposure: float = 1.0) -> np.ndarray:
    """Linear HDR RGB -> 8-bit sRGB, as cloudsky-sim's PNG: the ACES filmic fit (Narkowicz
    2015), then the sRGB transfer function."""
    x = np.maximum(rgb.astype(np.float64) * exposure, 0.0)
    mapped = np.clip((x * (2.51 * x + 0.03)) / (x * (2.43 * x + 0.59) + 0.14), 0.0, 1.0)
    srgb = np.where(mapped <= 0.0031308, 12.92 * mapped, 1.055 * np.power(mapped, 1.0 / 2.4) - 0.055)
    return np.rint(srgb * 255.0).astype(np.uint8)


def write_png(path, pixels: np.ndarray) -> None:
    """Writes an 8-bit (height, width) grey or (height, width, 3) RGB array as a PNG."""
    pixels = np.ascontiguousarray(pixels, np.uint8)
    height, width = pixels.shape[:2]
    colour_type = 0 if pixels.ndim == 2 else 2
    rows = pixels.reshape(height, -1)
    raw = b"".join(b"\x00" + rows[y].tobytes() for y in range(height))  # filter 0 per row

    def chunk(kind: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)

    header = struct.pack(">IIBBBBB", width, height, 8, colour_type, 0, 0, 0)
    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header) + chunk(b"IDAT", zlib.compress(raw, 6)) + chunk(b"IEND", b""))
