"""Exceptions: one class per csk_result error (cloudsky.h, "results")."""

from __future__ import annotations

from typing import Dict, Optional, Type

from . import _native as N

# csk_log_id (cloudsky.h): stable message IDs; new ones are appended.
LOG_IDS: Dict[int, str] = {
    0: "CSK_LOG_ID_NONE",
    1: "CSK_LOG_ID_NULL_POINTER",
    2: "CSK_LOG_ID_WRONG_STRUCTURE_TYPE",
    3: "CSK_LOG_ID_INCOMPATIBLE_VERSION",
    4: "CSK_LOG_ID_SETTING_NOT_FINITE",
    5: "CSK_LOG_ID_SETTING_OUT_OF_RANGE",
    6: "CSK_LOG_ID_SETTING_INCONSISTENT",
    7: "CSK_LOG_ID_UNKNOWN_ENUM_VALUE",
    8: "CSK_LOG_ID_FRAME_NOT_FINITE",
    9: "CSK_LOG_ID_FRAME_DEGENERATE",
    10: "CSK_LOG_ID_FRAME_INDEX_NOT_INCREASING",
    11: "CSK_LOG_ID_IMAGE_SIZE_MISMATCH",
    12: "CSK_LOG_ID_IMAGE_UNSUPPORTED_FORMAT",
    13: "CSK_LOG_ID_IMAGE_MISSING_USAGE",
    14: "CSK_LOG_ID_IMAGE_BAD_LAYOUT",
    15: "CSK_LOG_ID_VIEW_SIZE_OUT_OF_RANGE",
    16: "CSK_LOG_ID_VIEW_OF_OTHER_CONTEXT",
    17: "CSK_LOG_ID_DEVICE_MISSING_FEATURE",
    18: "CSK_LOG_ID_VULKAN_CALL_FAILED",
    19: "CSK_LOG_ID_OUT_OF_HOST_MEMORY",
    20: "CSK_LOG_ID_OUT_OF_DEVICE_MEMORY",
    21: "CSK_LOG_ID_FUNCTION_NOT_LOADED",
    22: "CSK_LOG_ID_UNKNOWN_PARAMETER",
    23: "CSK_LOG_ID_CONTEXT_CREATED",
    24: "CSK_LOG_ID_UNKNOWN_STRUCTURE",
    25: "CSK_LOG_ID_LAYOUT_NEEDS_SAMPLED_USAGE",
    26: "CSK_LOG_ID_LAYOUT_NEEDS_COLOR_ATTACHMENT_USAGE",
    27: "CSK_LOG_ID_LAYOUT_NEEDS_TRANSFER_SRC_USAGE",
    28: "CSK_LOG_ID_LAYOUT_NEEDS_TRANSFER_DST_USAGE",
    29: "CSK_LOG_ID_LAYOUT_NEEDS_SYNCHRONIZATION2",
    30: "CSK_LOG_ID_IMAGE_ACCESS_NOT_IN_STAGE",
    31: "CSK_LOG_ID_IMAGE_STAGE_NOT_ON_QUEUE",
    32: "CSK_LOG_ID_HOST_MEMORY_CALLBACK",
    33: "CSK_LOG_ID_TIMINGS_NOT_HELD",
    34: "CSK_LOG_ID_ENVIRONMENT_OVERRIDE",
    35: "CSK_LOG_ID_WEATHER_REGION_OUT_OF_MAP",
    36: "CSK_LOG_ID_WEATHER_DATA_TOO_SMALL",
    37: "CSK_LOG_ID_WEATHER_TEXEL_OUT_OF_RANGE",
    38: "CSK_LOG_ID_WEATHER_UPDATE_TOO_LARGE",
    39: "CSK_LOG_ID_WEATHER_STAGING_FULL",
    40: "CSK_LOG_ID_WEATHER_TRANSITION",
    41: "CSK_LOG_ID_FRAME_SLOT_IN_USE",
    42: "CSK_LOG_ID_UNKNOWN_FLAGS",
    43: "CSK_LOG_ID_NO_SUCH_QUEUE_FAMILY",
    44: "CSK_LOG_ID_SAME_IMAGE_TWICE",
    45: "CSK_LOG_ID_SETTINGS_LOOK_PARTIAL",
    46: "CSK_LOG_ID_NOT_AFTER_PREPARE",
    47: "CSK_LOG_ID_NO_CLOUD_SHADOW",
    48: "CSK_LOG_ID_WEATHER_NO_LAYER_MAP",
}


def result_name(code: int) -> str:
    """The C API's name of a csk_result (csk_result_to_string), e.g. "CSK_ERROR_OUT_OF_RANGE"."""
    return str(N.csk_result_to_string(int(code)).decode())


class CloudskyError(Exception):
    """A libcloudsky call returned a csk_result other than CSK_SUCCESS.

    Attributes:
        result: the result's name, e.g. ``"CSK_ERROR_OUT_OF_RANGE"``.
        code: the csk_result value (negative for errors, 1 for CSK_NOT_READY, 2 for
            CSK_NOT_AVAILABLE).
        message: what failed, naming the Python argument where one is to blame, and the
            library's log message when it logged one.
        log_id: the stable csk_log_id of that log message (``None`` when none was logged);
            ``log_name`` is its name, e.g. ``"CSK_LOG_ID_WEATHER_REGION_OUT_OF_MAP"``.
    """

    def __init__(self, code: int, message: str, log_id: Optional[int] = None):
        self.code = int(code)
        self.result = result_name(code)
        self.message = message
        self.log_id = log_id
        self.log_name = LOG_IDS.get(log_id, f"CSK_LOG_ID_{log_id}") if log_id is not None else None
        super().__init__(f"{message} [{self.result}]")


class NotReadyError(CloudskyError):
    """CSK_NOT_READY where the call did nothing: e.g. the weather staging ring is full until
    the GPU catches up; render a frame, then try again."""


class InvalidArgumentError(CloudskyError, ValueError):
    """CSK_ERROR_INVALID_ARGUMENT: a NULL pointer, a wrong type tag, an unknown name."""


class OutOfRangeError(CloudskyError, ValueError):
    """CSK_ERROR_OUT_OF_RANGE: a number is NaN, infinite or outside its documented range."""


class UnsupportedFormatError(CloudskyError, ValueError):
    """CSK_ERROR_UNSUPPORTED_FORMAT: an image format the library cannot use here."""


class SizeMismatchError(CloudskyError, ValueError):
    """CSK_ERROR_SIZE_MISMATCH: sizes disagree, are zero or too large (a weather region
    that leaves the map, a frame size outside 1..16384)."""


class UnsupportedDeviceError(CloudskyError, RuntimeError):
    """CSK_ERROR_UNSUPPORTED_DEVICE: the Vulkan device lacks a feature or limit."""


class IncompatibleVersionError(CloudskyError, RuntimeError):
    """CSK_ERROR_INCOMPATIBLE_VERSION: the shim and the library disagree on the headers."""


class InvalidStateError(CloudskyError, RuntimeError):
    """CSK_ERROR_INVALID_STATE: a call out of order."""


class RendererClosedError(InvalidStateError):
    """A call on a Renderer after close() (reported as CSK_ERROR_INVALID_STATE)."""


class OutOfHostMemoryError(CloudskyError, MemoryError):
    """CSK_ERROR_OUT_OF_HOST_MEMORY: CPU memory ran out."""


class OutOfDeviceMemoryError(CloudskyError, MemoryError):
    """CSK_ERROR_OUT_OF_DEVICE_MEMORY: GPU memory ran out."""


class VulkanError(CloudskyError, RuntimeError):
    """CSK_ERROR_VULKAN: a Vulkan call failed, or no usable Vulkan device was found."""


_BY_CODE: Dict[int, Type[CloudskyError]] = {
    N.CSK_NOT_READY: NotReadyError,
    N.CSK_ERROR_INVALID_ARGUMENT: InvalidArgumentError,
    N.CSK_ERROR_OUT_OF_RANGE: OutOfRangeError,
    N.CSK_ERROR_UNSUPPORTED_FORMAT: UnsupportedFormatError,
    N.CSK_ERROR_SIZE_MISMATCH: SizeMismatchError,
    N.CSK_ERROR_UNSUPPORTED_DEVICE: UnsupportedDeviceError,
    N.CSK_ERROR_INCOMPATIBLE_VERSION: IncompatibleVersionError,
    N.CSK_ERROR_INVALID_STATE: InvalidStateError,
    N.CSK_ERROR_OUT_OF_HOST_MEMORY: OutOfHostMemoryError,
    N.CSK_ERROR_OUT_OF_DEVICE_MEMORY: OutOfDeviceMemoryError,
    N.CSK_ERROR_VULKAN: VulkanError,
}


def error_for(code: int, message: str, log_id: Optional[int] = None) -> CloudskyError:
    """The exception for a csk_result: its class, or CloudskyError for a code this module
    does not know."""
    return _BY_CODE.get(int(code), CloudskyError)(code, message, log_id)
