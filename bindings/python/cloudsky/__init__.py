"""cloudsky: volumetric clouds and sky from libcloudsky, rendered on a headless Vulkan
device (Mesa's lavapipe where there is no GPU) into numpy arrays.

A thin layer over the C API (cloudsky.h): settings by name through its reflection
(csk_param_*), weather through csk_update_weather, errors as one exception class per
csk_result. The device, images and command buffers are the project's headless host
(sample_sim/host), reached through a small shim.

    >>> import cloudsky
    >>> image = cloudsky.render(width=256, height=144, preset="medium", sun=(35, 20))
    >>> image.shape, image.dtype        # linear RGB + cloud opacity
    ((144, 256, 4), dtype('float32'))

    >>> with cloudsky.Renderer(256, 144, settings={"coverage": 0.8}) as r:
    ...     for k in range(60):             # a flight: the temporal history follows
    ...         frame = r.render(camera=(0, 1500, -50.0 * k), time=k / 30, fps=30)
    ...     r.timings()                     # GPU ms per pass of the last frame
"""

from __future__ import annotations

from . import _native
from ._errors import (
    CloudskyError,
    IncompatibleVersionError,
    InvalidArgumentError,
    InvalidStateError,
    NotReadyError,
    OutOfDeviceMemoryError,
    OutOfHostMemoryError,
    OutOfRangeError,
    RendererClosedError,
    SizeMismatchError,
    UnsupportedDeviceError,
    UnsupportedFormatError,
    VulkanError,
    result_name,
)
from ._renderer import Renderer, render
from ._settings import ParamInfo, default_settings, params, presets


def library_version() -> str:
    """The linked libcloudsky's version, "major.minor.patch" (csk_get_version)."""
    v = _native.csk_get_version()
    return f"{(v >> 22) & 0x7F}.{(v >> 12) & 0x3FF}.{v & 0xFFF}"


__version__ = library_version()

__all__ = [
    "render",
    "Renderer",
    "params",
    "presets",
    "default_settings",
    "ParamInfo",
    "library_version",
    "result_name",
    "CloudskyError",
    "NotReadyError",
    "InvalidArgumentError",
    "OutOfRangeError",
    "UnsupportedFormatError",
    "SizeMismatchError",
    "UnsupportedDeviceError",
    "IncompatibleVersionError",
    "InvalidStateError",
    "RendererClosedError",
    "OutOfHostMemoryError",
    "OutOfDeviceMemoryError",
    "VulkanError",
]
