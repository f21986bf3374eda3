"""Settings by name, through the C API's reflection (csk_param_*, csk_settings_validate)."""

from __future__ import annotations

import ctypes
import math
import numbers
from typing import Any, Dict, List, Mapping, NamedTuple, Optional, Union

from . import _native as N
from ._errors import InvalidArgumentError, error_for

Number = Union[int, float]

_KIND_NAMES = {N.CSK_PARAM_KIND_FLOAT: "float", N.CSK_PARAM_KIND_UINT: "uint", N.CSK_PARAM_KIND_ENUM: "enum"}


class ParamInfo(NamedTuple):
    """One settings field, as csk_param_get_info describes it.

    ``kind`` is "float", "uint" or "enum" (enums are numbers: see ``description``);
    ``min_value``..``max_value`` is the inclusive valid range; ``default_value`` the value
    of the default preset (high); ``zero_is_default``: True for [0 = preset] and [enum]
    fields, False for [look] fields, where 0 is a meaningful value.
    """

    name: str
    unit: str
    description: str
    kind: str
    min_value: float
    max_value: float
    default_value: float
    zero_is_default: bool


def _info(index: int) -> ParamInfo:
    info = N.csk_param_info()
    r = N.csk_param_get_info(index, ctypes.byref(info))
    if r != N.CSK_SUCCESS:
        raise error_for(r, f"csk_param_get_info({index})")
    return ParamInfo(
        info.name.decode(),
        info.unit.decode(),
        info.description.decode(),
        _KIND_NAMES.get(info.kind, str(info.kind)),
        info.min_value,
        info.max_value,
        info.default_value,
        bool(info.zero_is_default),
    )


_PARAMS: List[ParamInfo] = [_info(i) for i in range(N.csk_param_count())]
_INDEX: Dict[str, int] = {p.name: i for i, p in enumerate(_PARAMS)}


def params() -> List[ParamInfo]:
    """Every settings field in the order of csk_settings: name, unit, description, kind,
    range and default (csk_param_get_info)."""
    return list(_PARAMS)


def presets() -> List[str]:
    """The preset names (csk_preset_name): reference, ultra, high, medium, low, paper."""
    names = []
    for value in range(1, 64):
        name = N.csk_preset_name(value)
        if name is None:
            break
        names.append(name.decode())
    return names


def preset_value(preset: Any, where: str) -> int:
    """csk_preset_from_name; InvalidArgumentError naming `where` for an unknown name."""
    if not isinstance(preset, str):
        raise TypeError(f"{where}: a preset name (one of {', '.join(presets())}), not {type(preset).__name__}")
    value = N.c_enum(0)
    r = N.csk_preset_from_name(preset.encode(), ctypes.byref(value))
    if r != N.CSK_SUCCESS:
        raise error_for(r, f"{where}: no preset named {preset!r} (one of {', '.join(presets())})")
    return value.value


def _index(name: Any, where: str) -> int:
    if not isinstance(name, str):
        raise TypeError(f"{where}: setting names are strings, not {type(name).__name__}")
    index = ctypes.c_uint32(0)
    r = N.csk_param_find(name.encode(), ctypes.byref(index))
    if r != N.CSK_SUCCESS:
        raise InvalidArgumentError(
            r, f"{where}: no setting named {name!r} (cloudsky.params() lists them; e.g. coverage, seed, jitter)"
        )
    return index.value


def _number(name: str, value: Any, where: str) -> float:
    info = _PARAMS[_INDEX[name]]
    if isinstance(value, str) and info.kind == "enum" and value in ("on", "off"):
        return 2.0 if value == "on" else 1.0  # CSK_TOGGLE_ON / _OFF, as cloudsky-sim's --set takes them
    if isinstance(value, bool):
        raise TypeError(
            f"{where}[{name!r}]: give a number"
            + (" or 'on'/'off' (True/False would read as the enum values 1/0)" if info.kind == "enum" else "")
        )
    if not isinstance(value, numbers.Real):
        raise TypeError(f"{where}[{name!r}]: a number, not {type(value).__name__} ({info.description})")
    v = float(value)
    if math.isnan(v) or math.isinf(v):
        raise ValueError(f"{where}[{name!r}]: {v} is not a finite number")
    return v


def apply(settings: N.csk_settings, values: Optional[Mapping[str, Any]], where: str) -> None:
    """Writes `values` (name -> number) into `settings` with csk_param_set. The range check
    is csk_settings_validate's (see validated)."""
    if values is None:
        return
    if not isinstance(values, Mapping):
        raise TypeError(f"{where}: a mapping of setting names to numbers, not {type(values).__name__}")
    for name, value in values.items():
        index = _index(name, where)
        v = _number(name, value, where)
        r = N.csk_param_set(ctypes.byref(settings), index, v)
        if r != N.CSK_SUCCESS:
            raise error_for(r, f"{where}[{name!r}]: {value!r} is not representable ({_PARAMS[index].kind})")


def validated(settings: N.csk_settings, where: str) -> N.csk_settings:
    """csk_settings_validate: the effective settings, or OutOfRangeError with its message."""
    effective = N.csk_settings()
    message = ctypes.c_char_p()
    r = N.csk_settings_validate(ctypes.byref(settings), ctypes.byref(effective), ctypes.byref(message))
    if r != N.CSK_SUCCESS:
        text = message.value.decode() if message.value else "invalid settings"
        raise error_for(r, f"{where}: {text}")
    return effective


def build(preset: str, values: Optional[Mapping[str, Any]], where: str) -> N.csk_settings:
    """csk_settings_default(preset) with `values` applied, validated."""
    s = N.csk_settings()
    p = preset_value(preset, "preset")
    r = N.csk_settings_default(p, ctypes.byref(s))
    if r != N.CSK_SUCCESS:
        raise error_for(r, f"preset: csk_settings_default({preset!r})")
    apply(s, values, where)
    return validated(s, where)


def to_dict(settings: N.csk_settings) -> Dict[str, Number]:
    """Every field by name (csk_param_get): floats for float fields, ints otherwise."""
    out: Dict[str, Number] = {}
    value = ctypes.c_double(0.0)
    for i, p in enumerate(_PARAMS):
        r = N.csk_param_get(ctypes.byref(settings), i, ctypes.byref(value))
        if r != N.CSK_SUCCESS:
            raise error_for(r, f"csk_param_get({p.name})")
        out[p.name] = value.value if p.kind == "float" else int(value.value)
    return out


def default_settings(preset: str = "high") -> Dict[str, Number]:
    """The complete settings of a preset by name (csk_settings_default)."""
    return to_dict(build(preset, None, "settings"))


__all__ = ["ParamInfo", "params", "presets", "default_settings"]
