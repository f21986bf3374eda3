"""ctypes declarations of libcloudsky's C API (cloudsky.h) and of the package's shim.

The structs mirror ``libcloudsky/include/cloudsky/cloudsky.h`` field for field; the shim
reports the C compiler's sizes and offsets (``pyhost_struct_size``,
``pyhost_struct_offset``), checked on import and by the tests. Nothing here is public API:
use :mod:`cloudsky`.
"""

from __future__ import annotations

import ctypes
import glob
import os
from ctypes import (
    POINTER,
    Structure,
    c_char,
    c_char_p,
    c_double,
    c_float,
    c_int,
    c_int32,
    c_size_t,
    c_uint32,
    c_uint64,
    c_void_p,
)
from typing import Any, List

# ---- enums (C enums are int-sized: every one has a 0x7FFFFFFF MAX_ENUM) -------------
c_enum = c_int32

CSK_SUCCESS = 0
CSK_NOT_READY = 1
CSK_NOT_AVAILABLE = 2  # 0.4.1: what was asked for will never be available
CSK_PRESET_VALUE = -3.0e38  # 0.4.1: in a [look] float field of csk_settings, "the preset's value"
CSK_ERROR_INVALID_ARGUMENT = -1
CSK_ERROR_OUT_OF_RANGE = -2
CSK_ERROR_UNSUPPORTED_FORMAT = -3
CSK_ERROR_SIZE_MISMATCH = -4
CSK_ERROR_UNSUPPORTED_DEVICE = -5
CSK_ERROR_INCOMPATIBLE_VERSION = -6
CSK_ERROR_INVALID_STATE = -7
CSK_ERROR_OUT_OF_HOST_MEMORY = -8
CSK_ERROR_OUT_OF_DEVICE_MEMORY = -9
CSK_ERROR_VULKAN = -10

CSK_STRUCTURE_TYPE_SETTINGS = 1
CSK_STRUCTURE_TYPE_TIMINGS = 4
CSK_STRUCTURE_TYPE_MEMORY_USAGE = 5
CSK_STRUCTURE_TYPE_WEATHER_UPDATE = 6
CSK_STRUCTURE_TYPE_WEATHER_STATE = 7
CSK_STRUCTURE_TYPE_WEATHER_LAYER = 10
CSK_MAX_CLOUD_LAYERS = 4

CSK_WEATHER_FORMAT_RGBA8_UNORM = 1
CSK_WEATHER_FORMAT_RGBA32_FLOAT = 2

CSK_PARAM_KIND_FLOAT = 1
CSK_PARAM_KIND_UINT = 2
CSK_PARAM_KIND_ENUM = 3

CSK_MAX_PASSES = 8

# The shim's ABI (pyhost_abi_version) this module was written for.
PYHOST_ABI_VERSION = 2


# ---- structs ---------------------------------------------------------------------------
class csk_settings(Structure):
    """Every parameter of the renderer (cloudsky.h). Read and written by name through
    csk_param_get / csk_param_set; the fields are listed for layout only."""

    _fields_ = [
        ("type", c_enum),
        ("next", c_void_p),
        ("preset", c_enum),
        # the look
        ("coverage", c_float),
        ("absorption", c_float),
        ("erosion", c_float),
        ("ambient", c_float),
        ("sun_intensity", c_float),
        ("phase_g", c_float),
        ("layer_bottom_m", c_float),
        ("wind_speed_mps", c_float),
        ("wind_direction_deg", c_float),
        ("seed", c_uint32),
        # world
        ("layer_top_m", c_float),
        ("planet_radius_m", c_float),
        ("world_period_m", c_float),
        ("base_noise_tiles", c_uint32),
        ("detail_noise_tiles", c_uint32),
        ("light_distance_m", c_float),
        ("max_distance_m", c_float),
        # quality
        ("integrator", c_enum),
        ("short_step_m", c_float),
        ("long_step_m", c_float),
        ("long_short_steps", c_enum),
        ("empty_samples_to_long", c_uint32),
        ("step_angle_scale", c_float),
        ("cheap_sample_first", c_enum),
        ("min_transmittance", c_float),
        ("max_steps", c_uint32),
        ("light_steps", c_uint32),
        ("light_detail", c_enum),
        ("jitter", c_enum),
        ("exact_filtering", c_enum),
        # diagnostics
        ("debug_output", c_enum),
        # temporal
        ("temporal_pattern", c_enum),
        ("temporal_new_weight", c_float),
        # lighting (0.3)
        ("scattering_octaves", c_uint32),
        ("octave_attenuation", c_float),
        ("octave_extinction", c_float),
        ("octave_eccentricity", c_float),
        ("ambient_model", c_enum),
        ("ground_albedo", c_float),
        ("aerial_perspective", c_enum),
        # speed (0.4)
        ("far_step_distance_m", c_float),
        ("march_segments", c_uint32),
        # more cloud layers (0.5)
        ("layer2_bottom_m", c_float), ("layer2_top_m", c_float), ("layer2_coverage", c_float), ("layer2_type", c_float),
        ("layer3_bottom_m", c_float), ("layer3_top_m", c_float), ("layer3_coverage", c_float), ("layer3_type", c_float),
        ("layer4_bottom_m", c_float), ("layer4_top_m", c_float), ("layer4_coverage", c_float), ("layer4_type", c_float),
        ("cirrus_coverage", c_float), ("cirrus_altitude_m", c_float),
    ]


class csk_param_info(Structure):
    _fields_ = [
        ("name", c_char_p),
        ("unit", c_char_p),
        ("description", c_char_p),
        ("kind", c_enum),
        ("min_value", c_double),
        ("max_value", c_double),
        ("default_value", c_double),
        ("zero_is_default", c_int),
    ]


class csk_weather_layer(Structure):
    _fields_ = [("type", c_enum), ("next", c_void_p), ("layer", c_uint32)]


class csk_weather_update(Structure):
    _fields_ = [
        ("type", c_enum),
        ("next", c_void_p),
        ("x", c_uint32),
        ("y", c_uint32),
        ("width", c_uint32),
        ("height", c_uint32),
        ("format", c_enum),
        ("texels", c_void_p),
        ("row_pitch_bytes", c_size_t),
        ("data_bytes", c_size_t),
        ("transition_s", c_double),
    ]


class csk_weather_state(Structure):
    _fields_ = [
        ("type", c_enum),
        ("next", c_void_p),
        ("map_size", c_uint32),
        ("transition_running", c_uint32),
        ("blend", c_float),
        ("transition_start_s", c_double),
        ("transition_end_s", c_double),
        ("drift", c_float),
        ("staging_bytes", c_uint64),
        ("staging_bytes_per_frame", c_uint64),
        ("staging_bytes_in_use", c_uint64),
        ("updates_staged", c_uint64),
        ("updates_recorded", c_uint64),
        ("host_owned", c_uint32),
    ]


class csk_pass_timing(Structure):
    _fields_ = [("name", c_char_p), ("gpu_ms", c_double)]


class csk_timings(Structure):
    _fields_ = [
        ("type", c_enum),
        ("next", c_void_p),
        ("frame_index", c_uint64),
        ("pass_count", c_uint32),
        ("passes", csk_pass_timing * CSK_MAX_PASSES),
        ("total_gpu_ms", c_double),
    ]


class csk_memory_usage(Structure):
    _fields_ = [
        ("type", c_enum),
        ("next", c_void_p),
        ("gpu_bytes", c_uint64),
        ("gpu_noise_bytes", c_uint64),
        ("gpu_weather_bytes", c_uint64),
        ("gpu_view_bytes", c_uint64),
        ("host_bytes", c_uint64),
        ("gpu_allocation_count", c_uint32),
    ]


STRUCTS = {
    cls.__name__: cls
    for cls in (
        csk_settings,
        csk_param_info,
        csk_weather_update,
        csk_weather_layer,
        csk_weather_state,
        csk_pass_timing,
        csk_timings,
        csk_memory_usage,
    )
}

# ---- the libraries ----------------------------------------------------------------------
_HERE = os.path.dirname(os.path.abspath(__file__))


def _find(pattern: str) -> str:
    matches = sorted(glob.glob(os.path.join(_HERE, pattern)))
    if not matches:
        raise ImportError(
            f"cloudsky: {pattern} is missing from {_HERE}; the package was not built "
            "(install it with `pip install ./bindings/python` from the cloudsky checkout)"
        )
    return matches[-1]


# The library first, by path (the shim's RPATH $ORIGIN finds the same file).
lib = ctypes.CDLL(_find("libcloudsky.so.*"))
shim = ctypes.CDLL(_find("libcloudsky_pyhost.so"))


def _declare(library: ctypes.CDLL, name: str, restype: Any, *argtypes: Any) -> Any:
    fn = getattr(library, name)
    fn.restype = restype
    fn.argtypes = list(argtypes)
    return fn


csk_context_p = c_void_p
csk_view_p = c_void_p
session_p = c_void_p

# cloudsky.h
csk_get_version = _declare(lib, "csk_get_version", c_uint32)
csk_result_to_string = _declare(lib, "csk_result_to_string", c_char_p, c_int32)
csk_settings_default = _declare(lib, "csk_settings_default", c_int32, c_enum, POINTER(csk_settings))
csk_settings_validate = _declare(
    lib, "csk_settings_validate", c_int32, POINTER(csk_settings), POINTER(csk_settings), POINTER(c_char_p)
)
csk_preset_name = _declare(lib, "csk_preset_name", c_char_p, c_enum)
csk_preset_from_name = _declare(lib, "csk_preset_from_name", c_int32, c_char_p, POINTER(c_enum))
csk_param_count = _declare(lib, "csk_param_count", c_uint32)
csk_param_get_info = _declare(lib, "csk_param_get_info", c_int32, c_uint32, POINTER(csk_param_info))
csk_param_find = _declare(lib, "csk_param_find", c_int32, c_char_p, POINTER(c_uint32))
csk_param_get = _declare(lib, "csk_param_get", c_int32, POINTER(csk_settings), c_uint32, POINTER(c_double))
csk_param_set = _declare(lib, "csk_param_set", c_int32, POINTER(csk_settings), c_uint32, c_double)
csk_set_settings = _declare(lib, "csk_set_settings", c_int32, csk_context_p, POINTER(csk_settings))
csk_get_settings = _declare(lib, "csk_get_settings", c_int32, csk_context_p, POINTER(csk_settings))
csk_update_weather = _declare(lib, "csk_update_weather", c_int32, csk_context_p, POINTER(csk_weather_update))
csk_set_weather_drift = _declare(lib, "csk_set_weather_drift", c_int32, csk_context_p, c_float)
csk_get_weather_state = _declare(lib, "csk_get_weather_state", c_int32, csk_context_p, POINTER(csk_weather_state))
csk_view_get_timings = _declare(lib, "csk_view_get_timings", c_int32, csk_view_p, POINTER(csk_timings))
csk_get_memory_usage = _declare(lib, "csk_get_memory_usage", c_int32, csk_context_p, POINTER(csk_memory_usage))

# cloudsky_metar.h: csk_metar_weather is kept as opaque bytes of the C compiler's size
# (pyhost_struct_size("csk_metar_weather")); only csk_metar_apply reads it.
csk_metar_parse = _declare(lib, "csk_metar_parse", c_int32, c_char_p, c_void_p, POINTER(c_char_p))
csk_metar_apply = _declare(
    lib,
    "csk_metar_apply",
    c_int32,
    c_void_p,  # const csk_metar_weather*
    c_uint32,  # seed
    POINTER(csk_settings),
    c_void_p,  # texels (RGBA8) or NULL
    c_size_t,  # texel_bytes
    c_uint32,  # map_size
    POINTER(c_char_p),
)

# the shim (src/pyhost.cpp)
pyhost_abi_version = _declare(shim, "pyhost_abi_version", c_uint32)
pyhost_header_version = _declare(shim, "pyhost_header_version", c_uint32)
pyhost_settings_size = _declare(shim, "pyhost_settings_size", c_size_t)
pyhost_struct_size = _declare(shim, "pyhost_struct_size", c_size_t, c_char_p)
pyhost_struct_offset = _declare(shim, "pyhost_struct_offset", c_size_t, c_char_p, c_char_p)
pyhost_create = _declare(
    shim,
    "pyhost_create",
    c_int32,
    c_uint32,  # width
    c_uint32,  # height
    POINTER(csk_settings),
    c_int,  # validation
    c_uint32,  # frames_in_flight
    c_char_p,  # device_filter
    c_uint32,  # weather_map_size
    c_uint64,  # staging_bytes_per_frame
    c_uint32,  # layer_weather_maps
    POINTER(session_p),
    POINTER(c_char),
    c_size_t,
)
pyhost_destroy = _declare(shim, "pyhost_destroy", None, session_p)
pyhost_context = _declare(shim, "pyhost_context", csk_context_p, session_p)
pyhost_view = _declare(shim, "pyhost_view", csk_view_p, session_p)
pyhost_device_name = _declare(shim, "pyhost_device_name", c_char_p, session_p)
pyhost_render = _declare(
    shim,
    "pyhost_render",
    c_int32,
    session_p,
    POINTER(c_double),  # camera[3]
    c_double,  # yaw
    c_double,  # pitch
    c_double,  # fov
    c_double,  # sun azimuth
    c_double,  # sun elevation
    c_double,  # time
    c_double,  # fps
    POINTER(c_double),  # velocity[3]
    c_uint32,  # frames
    c_int,  # reset_history
    c_void_p,  # color (float RGBA) or NULL
    c_void_p,  # cloud (float RGBA) or NULL
    POINTER(c_char),
    c_size_t,
)
pyhost_sun_transmittance = _declare(
    shim,
    "pyhost_sun_transmittance",
    c_int32,
    POINTER(csk_settings),
    POINTER(c_double),  # camera[3]
    c_double,  # yaw
    c_double,  # pitch
    c_double,  # fov
    c_double,  # sun azimuth
    c_double,  # sun elevation
    c_double,  # time
    c_uint32,  # map_size
    c_void_p,  # texels (RGBA8) or NULL
    c_float,  # drift
    c_uint32,  # threads
    POINTER(c_float),
    POINTER(c_char),
    c_size_t,
)
pyhost_log_count = _declare(shim, "pyhost_log_count", c_uint32, session_p)
pyhost_log_message = _declare(shim, "pyhost_log_message", c_char_p, session_p, c_uint32, POINTER(c_int32))
pyhost_validation_count = _declare(shim, "pyhost_validation_count", c_uint32, session_p)
pyhost_validation_message = _declare(shim, "pyhost_validation_message", c_char_p, session_p, c_uint32)

SIZE_MAX = ctypes.c_size_t(-1).value


def layout_mismatches() -> List[str]:
    """Every difference between these ctypes structs and the C compiler's layout, as text;
    empty when they agree."""
    problems = []
    for name, cls in STRUCTS.items():
        c_size = pyhost_struct_size(name.encode())
        if c_size != ctypes.sizeof(cls):
            problems.append(f"sizeof({name}): C {c_size}, ctypes {ctypes.sizeof(cls)}")
        for field in (f[0] for f in cls._fields_):
            c_offset = pyhost_struct_offset(name.encode(), field.encode())
            py_offset = getattr(cls, field).offset
            if c_offset != py_offset:
                problems.append(f"offsetof({name}, {field}): C {c_offset}, ctypes {py_offset}")
    return problems


if pyhost_abi_version() != PYHOST_ABI_VERSION:
    raise ImportError(
        f"cloudsky: the native shim has ABI {pyhost_abi_version()}, this module expects "
        f"{PYHOST_ABI_VERSION}: reinstall the package"
    )
_mismatch = layout_mismatches()
if _mismatch:
    raise ImportError("cloudsky: ctypes structs disagree with cloudsky.h: " + "; ".join(_mismatch))
