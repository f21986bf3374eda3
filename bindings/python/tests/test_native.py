"""The ctypes declarations against the C compiler's layout, and the names against cloudsky.h."""

import ctypes
import re

import pytest

import cloudsky
from cloudsky import _errors, _native

from conftest import ROOT

HEADER = ROOT / "libcloudsky" / "include" / "cloudsky" / "cloudsky.h"


def test_settings_size_matches_the_shim():
    assert ctypes.sizeof(_native.csk_settings) == _native.pyhost_settings_size()


def test_every_struct_layout_matches():
    assert _native.layout_mismatches() == []
    for name, cls in _native.STRUCTS.items():
        assert _native.pyhost_struct_size(name.encode()) == ctypes.sizeof(cls), name


def test_settings_fields_are_the_params_in_order():
    names = [f for f, _ in _native.csk_settings._fields_ if f not in ("type", "next")]
    assert names == [p.name for p in cloudsky.params()]


def test_versions_agree():
    import importlib.metadata

    assert cloudsky.library_version() == cloudsky.__version__
    try:
        assert importlib.metadata.version("cloudsky") == cloudsky.library_version(), "pyproject.toml's version"
    except importlib.metadata.PackageNotFoundError:
        pass  # run from the source tree, not installed
    header = _native.pyhost_header_version()
    assert (header >> 22, (header >> 12) & 0x3FF) == tuple(int(v) for v in cloudsky.__version__.split(".")[:2])


def _enum_values(text, enum):
    body = re.search(r"typedef enum %s \{(.*?)\} %s;" % (enum, enum), text, re.S).group(1)
    body = re.sub(r"/\*.*?\*/", "", body, flags=re.S)
    return {m.group(1): int(m.group(2), 0) for m in re.finditer(r"(CSK_\w+)\s*=\s*(-?\w+)", body)}


@pytest.mark.skipif(not HEADER.is_file(), reason="not run from a cloudsky checkout (no cloudsky.h)")
def test_results_and_log_ids_match_the_header():
    text = HEADER.read_text()
    results = _enum_values(text, "csk_result")
    for name, value in results.items():
        if name == "CSK_RESULT_MAX_ENUM":
            continue
        assert getattr(_native, name) == value, name
        assert cloudsky.result_name(value) == name
        if value < 0:
            assert _errors.error_for(value, "x").result == name
    log_ids = {v: k for k, v in _enum_values(text, "csk_log_id").items() if k != "CSK_LOG_ID_MAX_ENUM"}
    assert _errors.LOG_IDS == log_ids


def test_params_presets_and_defaults():
    names = {p.name for p in cloudsky.params()}
    assert {"coverage", "seed", "jitter", "temporal_pattern"} <= names
    coverage = next(p for p in cloudsky.params() if p.name == "coverage")
    assert coverage.kind == "float" and coverage.min_value == 0.0 and coverage.max_value == 4.0
    assert cloudsky.presets() == ["reference", "ultra", "high", "medium", "low", "paper"]
    high, low = cloudsky.default_settings("high"), cloudsky.default_settings("low")
    assert set(high) == names and high != low
    assert isinstance(high["seed"], int) and isinstance(high["coverage"], float)
