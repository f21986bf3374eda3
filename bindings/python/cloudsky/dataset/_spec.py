"""The dataset spec: its schema check (every error names the field) and the drawing of
sample i's parameters from it (a function of the spec and i alone).

docs/datasets.md documents every field; DEFAULTS below holds their defaults.
"""

from __future__ import annotations

import copy
import hashlib
import json
import math
import numbers
import pathlib
from typing import Any, Dict, List, Mapping, Sequence, Tuple

import numpy as np

from .. import _settings

OUTPUTS = ("exr", "png", "mask", "sky")
WEATHER_KINDS = ("generated", "uniform", "metar")
MAP_SIZES = (256, 512, 1024, 2048, 4096)
# What every sample starts from, before the spec's own settings: no per-pixel jitter (its
# noise follows the view's absolute frame index, so a sample would depend on how many frames
# its renderer drew before it) and every pixel marched each frame, so one frame is a whole
# image. A spec may set temporal_pattern back to a preset's (with "frames" to fill the history).
BASE_SETTINGS = {"jitter": "off", "temporal_pattern": 1}
# Settings the dataset sets itself.
RESERVED_SETTINGS = ("debug_output", "preset")


class SpecError(ValueError):
    """A spec that the schema refuses; ``field`` is the dotted path of the bad field
    (``camera.altitude``, ``weather[1].reports[0]``), ``str()`` says what is wrong."""

    def __init__(self, field: str, message: str) -> None:
        super().__init__(f"{field}: {message}")
        self.field = field


# ---- values and distributions -------------------------------------------------------------
def _is_number(v: Any) -> bool:
    return isinstance(v, numbers.Real) and not isinstance(v, bool) and math.isfinite(float(v))


def _check_number(where: str, v: Any, lo: float = -math.inf, hi: float = math.inf) -> float:
    if not _is_number(v):
        raise SpecError(where, f"a finite number, not {json.dumps(v) if _jsonable(v) else type(v).__name__}")
    if not lo <= float(v) <= hi:
        raise SpecError(where, f"{v} is outside {lo:g}..{hi:g}")
    return float(v)


def _jsonable(v: Any) -> bool:
    try:
        json.dumps(v)
        return True
    except (TypeError, ValueError):
        return False


def _check_int(where: str, v: Any, lo: int, hi: int) -> int:
    if isinstance(v, bool) or not isinstance(v, numbers.Integral):
        raise SpecError(where, f"an integer, not {json.dumps(v) if _jsonable(v) else type(v).__name__}")
    if not lo <= int(v) <= hi:
        raise SpecError(where, f"{v} is outside {lo}..{hi}")
    return int(v)


def _check_keys(where: str, value: Any, allowed: Sequence[str], required: Sequence[str] = ()) -> Dict[str, Any]:
    if not isinstance(value, Mapping):
        raise SpecError(where or "spec", f"an object, not {type(value).__name__}")
    for key in value:
        if key not in allowed:
            raise SpecError(_join(where, str(key)), f"unknown field (known here: {', '.join(allowed)})")
    for key in required:
        if key not in value:
            raise SpecError(_join(where, key), "required")
    return dict(value)


def _join(where: str, key: str) -> str:
    return f"{where}.{key}" if where else key


def check_distribution(where: str, value: Any, lo: float = -math.inf, hi: float = math.inf) -> Any:
    """A number, or {"uniform": [a, b]}, {"normal": [mean, sd]} (optional "clip": [a, b]), or
    {"choice": [v, ...]} (optional "weights"), every value inside lo..hi."""
    if _is_number(value):
        return _check_number(where, value, lo, hi)
    if not isinstance(value, Mapping):
        raise SpecError(where, 'a number or a distribution ({"uniform": [a, b]}, {"normal": [mean, sd]}, {"choice": [...]})')
    kinds = [k for k in ("uniform", "normal", "choice") if k in value]
    if len(kinds) != 1:
        raise SpecError(where, 'one of "uniform", "normal", "choice"' + (f", not {', '.join(kinds)}" if kinds else ""))
    kind = kinds[0]
    allowed = {"uniform": ["uniform"], "normal": ["normal", "clip"], "choice": ["choice", "weights"]}[kind]
    d = _check_keys(where, value, allowed)
    if kind == "uniform":
        a, b = _pair(_join(where, "uniform"), d["uniform"], lo, hi)
        if a > b:
            raise SpecError(_join(where, "uniform"), f"the low bound {a:g} is above the high bound {b:g}")
        return {"uniform": [a, b]}
    if kind == "normal":
        mean, sd = _pair(_join(where, "normal"), d["normal"])
        if sd < 0:
            raise SpecError(_join(where, "normal[1]"), f"the standard deviation {sd:g} is negative")
        a, b = _pair(_join(where, "clip"), d.get("clip", [-math.inf, math.inf]), lo, hi, allow_inf=True)
        if a > b:
            raise SpecError(_join(where, "clip"), f"the low bound {a:g} is above the high bound {b:g}")
        # Drawn values are clipped to the field's own range too.
        return {"normal": [mean, sd], "clip": [max(a, lo), min(b, hi)]}
    choices = _choices(_join(where, "choice"), d["choice"], lambda w, v: _check_number(w, v, lo, hi))
    return {"choice": choices, **_weights(where, d, len(choices))}


def _pair(where: str, value: Any, lo: float = -math.inf, hi: float = math.inf, allow_inf: bool = False) -> Tuple[float, float]:
    if not isinstance(value, (list, tuple)) or len(value) != 2:
        raise SpecError(where, "two numbers [a, b]")
    if allow_inf:
        out = []
        for k, v in enumerate(value):
            if isinstance(v, numbers.Real) and not isinstance(v, bool) and math.isinf(float(v)):
                out.append(float(v))
            else:
                out.append(_check_number(f"{where}[{k}]", v, lo, hi))
        return out[0], out[1]
    return _check_number(f"{where}[0]", value[0], lo, hi), _check_number(f"{where}[1]", value[1], lo, hi)


def _choices(where: str, value: Any, check) -> List[Any]:
    if not isinstance(value, (list, tuple)) or not value:
        raise SpecError(where, "a non-empty list")
    return [check(f"{where}[{k}]", v) for k, v in enumerate(value)]


def _weights(where: str, d: Mapping[str, Any], n: int) -> Dict[str, Any]:
    if "weights" not in d:
        return {}
    w = d["weights"]
    if not isinstance(w, (list, tuple)) or len(w) != n:
        raise SpecError(_join(where, "weights"), f"a list of {n} numbers, one per choice")
    weights = [_check_number(f"{where}.weights[{k}]", v, 0.0) for k, v in enumerate(w)]
    if sum(weights) <= 0:
        raise SpecError(_join(where, "weights"), "all zero")
    return {"weights": weights}


def check_choice(where: str, value: Any, check) -> Any:
    """A value checked by `check`, or {"choice": [...]} (optional "weights") of such values."""
    if isinstance(value, Mapping) and "choice" in value:
        d = _check_keys(where, value, ["choice", "weights"])
        choices = _choices(_join(where, "choice"), d["choice"], check)
        return {"choice": choices, **_weights(where, d, len(choices))}
    return check(where, value)


def draw(rng: np.random.Generator, d: Any) -> Any:
    """One value of a checked distribution (a constant draws nothing from `rng`)."""
    if not isinstance(d, Mapping):
        return d
    if "uniform" in d:
        a, b = d["uniform"]
        return float(rng.uniform(a, b)) if a < b else float(a)
    if "normal" in d:
        mean, sd = d["normal"]
        a, b = d.get("clip", [-math.inf, math.inf])
        return float(min(max(rng.normal(mean, sd), a), b))
    choices = d["choice"]
    if "weights" in d:
        p = np.asarray(d["weights"], np.float64)
        k = int(rng.choice(len(choices), p=p / p.sum()))
    else:
        k = int(rng.integers(len(choices)))
    return copy.deepcopy(choices[k])


# ---- the spec -------------------------------------------------------------------------------
DEFAULTS: Dict[str, Any] = {
    "version": 1,
    "seed": 0,
    "resolution": [256, 144],
    "preset": "medium",
    "frames": 1,
    "fps": 60.0,
    "settings": {},
    "camera": {
        "x": {"uniform": [-30000.0, 30000.0]},
        "z": {"uniform": [-30000.0, 30000.0]},
        "altitude": {"uniform": [200.0, 1400.0]},
        "heading": {"uniform": [0.0, 360.0]},
        "pitch": {"uniform": [-2.0, 30.0]},
        "fov": 60.0,
    },
    "sun": {"azimuth": {"uniform": [0.0, 360.0]}, "elevation": {"uniform": [3.0, 70.0]}},
    "time": {"uniform": [0.0, 3600.0]},
    "weather": [{"kind": "generated"}],
    "weather_drift": 0.0,
    "outputs": ["exr", "png", "mask", "sky"],
    "mask_threshold": 0.5,
    "overrides": {},
}
TOP_FIELDS = ["samples"] + list(DEFAULTS)
GENERATED_DEFAULTS = {
    "map_size": 512,
    "coverage": {"uniform": [0.15, 0.75]},
    "coverage_variation": 0.35,
    "scale": 24.0,
    "type": {"uniform": [0.2, 0.8]},
    "type_variation": 0.4,
}
UNIFORM_DEFAULTS = {"map_size": 512, "coverage": {"uniform": [0.0, 1.0]}, "type": 0.5}
METAR_DEFAULTS = {"map_size": 512, "pick": "random"}


def _check_resolution(where: str, v: Any) -> List[int]:
    if not isinstance(v, (list, tuple)) or len(v) != 2:
        raise SpecError(where, "[width, height] in pixels")
    return [_check_int(f"{where}[0]", v[0], 1, 16384), _check_int(f"{where}[1]", v[1], 1, 16384)]


def _check_preset(where: str, v: Any) -> str:
    names = _settings.presets()
    if v not in names:
        raise SpecError(where, f"{json.dumps(v) if _jsonable(v) else v!r} is not a preset (one of {', '.join(names)})")
    return str(v)


def _check_settings(where: str, value: Any) -> Dict[str, Any]:
    if not isinstance(value, Mapping):
        raise SpecError(where, f"an object of setting names (cloudsky.params()), not {type(value).__name__}")
    infos = {p.name: p for p in _settings.params()}
    out: Dict[str, Any] = {}
    for name, v in value.items():
        field = _join(where, str(name))
        if name not in infos:
            raise SpecError(field, "no setting of that name (cloudsky.params() lists them)")
        if name in RESERVED_SETTINGS:
            raise SpecError(field, "set by the dataset itself (the EXR's depth needs debug_output; use \"preset\")")
        info = infos[name]
        if info.kind == "enum" and v in ("on", "off"):
            v = 2.0 if v == "on" else 1.0
        d = check_distribution(field, v, info.min_value, info.max_value)
        if name == "jitter" and d != 1.0:
            raise SpecError(
                field,
                "only off (1): the jitter's noise follows the view's absolute frame index, so a "
                "sample would depend on the frames its worker rendered before it",
            )
        if info.kind != "float":
            for c in d.get("choice", []) if isinstance(d, Mapping) else [d]:
                if float(c) != int(c):
                    raise SpecError(field, f"{c:g} is not a whole number ({info.kind} field)")
            if isinstance(d, Mapping) and "choice" not in d:
                raise SpecError(field, f"an integer field ({info.kind}): a number or a choice, not a range")
        out[str(name)] = d
    return out


def _check_weather_source(where: str, value: Any) -> Dict[str, Any]:
    if not isinstance(value, Mapping):
        raise SpecError(where, f"an object with a \"kind\" ({', '.join(WEATHER_KINDS)})")
    kind = value.get("kind")
    if kind not in WEATHER_KINDS:
        raise SpecError(_join(where, "kind"), f"one of {', '.join(WEATHER_KINDS)}, not {json.dumps(kind) if _jsonable(kind) else kind!r}")
    defaults = {"generated": GENERATED_DEFAULTS, "uniform": UNIFORM_DEFAULTS, "metar": METAR_DEFAULTS}[kind]
    allowed = ["kind", "weight"] + list(defaults) + (["reports"] if kind == "metar" else [])
    d = _check_keys(where, value, allowed, ["reports"] if kind == "metar" else [])
    out: Dict[str, Any] = {"kind": kind, "weight": _check_number(_join(where, "weight"), d.get("weight", 1.0), 0.0)}
    map_size = d.get("map_size", defaults["map_size"])
    if map_size not in MAP_SIZES:
        raise SpecError(_join(where, "map_size"), f"one of {', '.join(map(str, MAP_SIZES))}, not {map_size}")
    out["map_size"] = int(map_size)
    if kind == "metar":
        reports = d["reports"]
        if not isinstance(reports, (list, tuple)) or not reports:
            raise SpecError(_join(where, "reports"), "a non-empty list of METAR report strings")
        for k, r in enumerate(reports):
            if not isinstance(r, str) or not r.strip():
                raise SpecError(f"{where}.reports[{k}]", "a METAR report string")
        out["reports"] = list(reports)
        pick = d.get("pick", "random")
        if pick not in ("random", "cycle"):
            raise SpecError(_join(where, "pick"), f'"random" or "cycle" (sample i takes report i mod n), not {pick!r}')
        out["pick"] = pick
        return out
    ranges = {"coverage": (0.0, 1.0), "coverage_variation": (0.0, 1.0), "scale": (1.0, 4096.0), "type": (0.0, 1.0),
              "type_variation": (0.0, 1.0)}
    for key in defaults:
        if key == "map_size":
            continue
        out[key] = check_distribution(_join(where, key), d.get(key, defaults[key]), *ranges[key])
    return out


def _check_camera(where: str, value: Any) -> Dict[str, Any]:
    d = _check_keys(where, value, list(DEFAULTS["camera"]))
    ranges = {"x": (-1e12, 1e12), "z": (-1e12, 1e12), "altitude": (-1e5, 1e7), "heading": (-1e6, 1e6),
              "pitch": (-90.0, 90.0), "fov": (0.01, 179.0)}
    return {k: check_distribution(_join(where, k), d.get(k, DEFAULTS["camera"][k]), *ranges[k]) for k in ranges}


SUN_ANGLES = ("azimuth", "elevation")
SUN_PLACE = ("latitude", "longitude", "day_of_year", "utc_hour")


def _check_sun(where: str, value: Any) -> Dict[str, Any]:
    d = _check_keys(where, value, list(SUN_ANGLES + SUN_PLACE))
    if any(k in d for k in SUN_PLACE):
        if any(k in d for k in SUN_ANGLES):
            raise SpecError(where, "either azimuth and elevation, or latitude, longitude, day_of_year and utc_hour")
        ranges = {"latitude": (-90.0, 90.0), "longitude": (-180.0, 180.0), "day_of_year": (1.0, 366.0),
                  "utc_hour": (0.0, 24.0)}
        for k in ("latitude", "day_of_year", "utc_hour"):
            if k not in d:
                raise SpecError(_join(where, k), "required with latitude/day_of_year/utc_hour")
        return {k: check_distribution(_join(where, k), d.get(k, 0.0), *ranges[k]) for k in SUN_PLACE}
    ranges = {"azimuth": (-1e6, 1e6), "elevation": (-90.0, 90.0)}
    return {k: check_distribution(_join(where, k), d.get(k, DEFAULTS["sun"][k]), *ranges[k]) for k in SUN_ANGLES}


def _check_override(where: str, value: Any) -> Dict[str, Any]:
    d = _check_keys(where, value, ["settings", "camera", "sun", "time", "preset", "frames"])
    out: Dict[str, Any] = {}
    if "settings" in d:
        out["settings"] = _check_settings(_join(where, "settings"), d["settings"])
    if "camera" in d:
        c = _check_keys(_join(where, "camera"), d["camera"], list(DEFAULTS["camera"]))
        out["camera"] = {k: _check_number(f"{where}.camera.{k}", v) for k, v in c.items()}
    if "sun" in d:
        s = _check_keys(_join(where, "sun"), d["sun"], list(SUN_ANGLES))
        out["sun"] = {k: _check_number(f"{where}.sun.{k}", v) for k, v in s.items()}
    if "time" in d:
        out["time"] = _check_number(_join(where, "time"), d["time"])
    if "preset" in d:
        out["preset"] = _check_preset(_join(where, "preset"), d["preset"])
    if "frames" in d:
        out["frames"] = _check_int(_join(where, "frames"), d["frames"], 1, 100000)
    for key, v in out.get("settings", {}).items():
        if isinstance(v, Mapping):
            raise SpecError(f"{where}.settings.{key}", "a fixed value here, not a distribution")
    return out


def check(spec: Any) -> Dict[str, Any]:
    """The spec with every default filled in, or SpecError naming the first bad field."""
    d = _check_keys("", spec, TOP_FIELDS, ["samples"])
    out: Dict[str, Any] = {}
    version = d.get("version", 1)
    if version != 1:
        raise SpecError("version", f"this cloudsky reads version 1 specs, not {version!r}")
    out["version"] = 1
    out["samples"] = _check_int("samples", d["samples"], 1, 10**9)
    out["seed"] = _check_int("seed", d.get("seed", 0), 0, 2**63 - 1)
    out["resolution"] = check_choice("resolution", d.get("resolution", DEFAULTS["resolution"]), _check_resolution)
    out["preset"] = check_choice("preset", d.get("preset", DEFAULTS["preset"]), _check_preset)
    out["frames"] = _check_int("frames", d.get("frames", 1), 1, 100000)
    out["fps"] = _check_number("fps", d.get("fps", 60.0), 1e-3, 1e6)
    out["settings"] = _check_settings("settings", d.get("settings", {}))
    out["camera"] = _check_camera("camera", d.get("camera", {}))
    out["sun"] = _check_sun("sun", d.get("sun", DEFAULTS["sun"]))
    out["time"] = check_distribution("time", d.get("time", DEFAULTS["time"]), -1e12, 1e12)
    weather = d.get("weather", DEFAULTS["weather"])
    if isinstance(weather, Mapping):
        weather = [weather]
    if not isinstance(weather, (list, tuple)) or not weather:
        raise SpecError("weather", "a weather source object, or a non-empty list of them")
    out["weather"] = [_check_weather_source(f"weather[{k}]", w) for k, w in enumerate(weather)]
    if sum(w["weight"] for w in out["weather"]) <= 0:
        raise SpecError("weather", "every source has weight 0")
    out["weather_drift"] = check_distribution("weather_drift", d.get("weather_drift", 0.0), 0.0, 4.0)
    outputs = d.get("outputs", DEFAULTS["outputs"])
    if not isinstance(outputs, (list, tuple)) or not outputs:
        raise SpecError("outputs", f"a non-empty list of {', '.join(OUTPUTS)}")
    for k, o in enumerate(outputs):
        if o not in OUTPUTS:
            raise SpecError(f"outputs[{k}]", f"one of {', '.join(OUTPUTS)}, not {o!r}")
    out["outputs"] = [o for o in OUTPUTS if o in outputs]
    out["mask_threshold"] = _check_number("mask_threshold", d.get("mask_threshold", 0.5), 0.0, 1.0)
    overrides = d.get("overrides", {})
    if not isinstance(overrides, Mapping):
        raise SpecError("overrides", "an object: sample index (a string) -> fixed values")
    out["overrides"] = {}
    for key, value in overrides.items():
        where = f"overrides.{key}"
        if not (isinstance(key, str) and key.isdigit()) or int(key) >= out["samples"]:
            raise SpecError(where, f"not a sample index 0..{out['samples'] - 1}")
        out["overrides"][str(int(key))] = _check_override(where, value)
    return out


def load(path: pathlib.Path) -> Dict[str, Any]:
    """Reads a spec file (JSON; YAML when it ends in .yaml or .yml and PyYAML is there) and
    checks it. SpecError names the bad field; a file that does not parse raises SpecError
    with field "spec"."""
    text = pathlib.Path(path).read_text()
    if str(path).endswith((".yaml", ".yml")):
        try:
            import yaml  # type: ignore[import-untyped]
        except ImportError:
            raise SpecError("spec", "a YAML spec needs PyYAML (pip install pyyaml), or write it as JSON") from None
        try:
            raw = yaml.safe_load(text)
        except yaml.YAMLError as e:
            raise SpecError("spec", f"not valid YAML: {e}") from None
    else:
        try:
            raw = json.loads(text)
        except json.JSONDecodeError as e:
            raise SpecError("spec", f"not valid JSON: {e}") from None
    return check(raw)


def digest(spec: Mapping[str, Any]) -> str:
    """A SHA-256 of the checked spec (canonical JSON): a dataset folder belongs to one."""
    return hashlib.sha256(json.dumps(spec, sort_keys=True, separators=(",", ":")).encode()).hexdigest()


# ---- sample i ---------------------------------------------------------------------------------
def sun_from_place(latitude: float, longitude: float, day_of_year: float, utc_hour: float) -> Tuple[float, float]:
    """(azimuth from north toward east, elevation), degrees, of the sun at a place and UTC time:
    NOAA's general solar position formulas (Spencer's series; about 0.1 degree). cloudsky's
    azimuth is from -Z toward +X, so -Z is north and +X east."""
    gamma = 2.0 * math.pi / 365.0 * (day_of_year - 1.0 + (utc_hour - 12.0) / 24.0)
    eqtime = 229.18 * (0.000075 + 0.001868 * math.cos(gamma) - 0.032077 * math.sin(gamma)
                       - 0.014615 * math.cos(2 * gamma) - 0.040849 * math.sin(2 * gamma))
    decl = (0.006918 - 0.399912 * math.cos(gamma) + 0.070257 * math.sin(gamma) - 0.006758 * math.cos(2 * gamma)
            + 0.000907 * math.sin(2 * gamma) - 0.002697 * math.cos(3 * gamma) + 0.00148 * math.sin(3 * gamma))
    true_solar_min = utc_hour * 60.0 + eqtime + 4.0 * longitude
    hour_angle = math.radians(true_solar_min / 4.0 - 180.0)
    lat = math.radians(latitude)
    cos_zenith = math.sin(lat) * math.sin(decl) + math.cos(lat) * math.cos(decl) * math.cos(hour_angle)
    elevation = 90.0 - math.degrees(math.acos(max(-1.0, min(1.0, cos_zenith))))
    azimuth = math.degrees(math.atan2(math.sin(hour_angle),
                                      math.cos(hour_angle) * math.sin(lat) - math.tan(decl) * math.cos(lat))) + 180.0
    return azimuth % 360.0, elevation


def sample(spec: Mapping[str, Any], index: int) -> Dict[str, Any]:
    """The parameters of sample `index` (JSON-able): a function of the checked spec and the
    index alone. The draws come from their own generator (PCG64 seeded by
    SeedSequence(spec seed, spawn_key=(index,))), in a fixed order."""
    rng = np.random.Generator(np.random.PCG64(np.random.SeedSequence(spec["seed"], spawn_key=(index,))))
    p: Dict[str, Any] = {"sample": index}
    p["resolution"] = list(draw(rng, spec["resolution"]))
    p["preset"] = draw(rng, spec["preset"])
    p["frames"] = spec["frames"]
    p["fps"] = spec["fps"]
    p["settings"] = {k: draw(rng, v) for k, v in spec["settings"].items()}
    cam = {k: draw(rng, v) for k, v in spec["camera"].items()}
    p["camera"] = [cam["x"], cam["altitude"], cam["z"]]
    p["heading"], p["pitch"], p["fov"] = cam["heading"], cam["pitch"], cam["fov"]
    sun = {k: draw(rng, v) for k, v in spec["sun"].items()}
    if "latitude" in sun:
        p["sun_place"] = sun
        p["sun"] = list(sun_from_place(sun["latitude"], sun["longitude"], sun["day_of_year"], sun["utc_hour"]))
    else:
        p["sun"] = [sun["azimuth"], sun["elevation"]]
    p["time"] = draw(rng, spec["time"])
    weights = np.asarray([w["weight"] for w in spec["weather"]], np.float64)
    source = spec["weather"][int(rng.choice(len(weights), p=weights / weights.sum()))] if len(weights) > 1 else spec["weather"][0]
    w: Dict[str, Any] = {"kind": source["kind"], "map_size": source["map_size"]}
    if source["kind"] == "metar":
        n = len(source["reports"])
        w["report"] = source["reports"][index % n if source["pick"] == "cycle" else int(rng.integers(n))]
    else:
        for key in source:
            if key not in ("kind", "weight", "map_size"):
                w[key] = draw(rng, source[key])
    w["map_seed"] = int(rng.integers(0, 2**32))
    p["weather"] = w
    p["weather_drift"] = draw(rng, spec["weather_drift"])
    o = spec["overrides"].get(str(index))
    if o:
        p["settings"].update(o.get("settings", {}))
        if "camera" in o:
            c = o["camera"]
            p["camera"] = [c.get("x", p["camera"][0]), c.get("altitude", p["camera"][1]), c.get("z", p["camera"][2])]
            for k in ("heading", "pitch", "fov"):
                p[k] = c.get(k, p[k])
        if "sun" in o:
            p["sun"] = [o["sun"].get("azimuth", p["sun"][0]), o["sun"].get("elevation", p["sun"][1])]
            p.pop("sun_place", None)
        for k in ("time", "preset", "frames"):
            if k in o:
                p[k] = o[k]
    return p
