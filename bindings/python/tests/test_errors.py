"""Bad input: a Python exception that names the argument, never a crash."""

import numpy as np
import pytest

import cloudsky

from conftest import make_renderer


def weather(dtype=np.float32, shape=(8, 8, 4)):
    return np.zeros(shape, dtype)


@pytest.mark.parametrize("dtype", [np.float64, np.int32, np.uint16, np.float16])
def test_weather_wrong_dtype(shared, dtype):
    with pytest.raises(TypeError, match="array: dtype"):
        shared.update_weather(weather(dtype))


def test_weather_not_an_array(shared):
    with pytest.raises(TypeError, match="array"):
        shared.update_weather([[0, 0, 0, 0]])


@pytest.mark.parametrize("shape", [(8, 8, 3), (8, 8), (8, 8, 4, 1), (0, 8, 4)])
def test_weather_wrong_shape(shared, shape):
    with pytest.raises(ValueError, match="array: shape"):
        shared.update_weather(weather(shape=shape))


def test_weather_not_contiguous(shared):
    with pytest.raises(ValueError, match="array: not C-contiguous"):
        shared.update_weather(weather(shape=(8, 16, 4))[:, ::2])


def test_weather_nan(shared):
    a = weather()
    a[3, 5, 0] = np.nan
    with pytest.raises(ValueError, match=r"array: texel \(row 3, column 5\) channel R"):
        shared.update_weather(a)


def test_weather_out_of_range_value(shared):
    a = weather()
    a[1, 2, 2] = 1.5
    with pytest.raises(cloudsky.OutOfRangeError) as e:
        shared.update_weather(a)
    assert e.value.result == "CSK_ERROR_OUT_OF_RANGE" and e.value.code == -2
    assert e.value.log_name == "CSK_LOG_ID_WEATHER_TEXEL_OUT_OF_RANGE"
    assert "update_weather" in e.value.message


def test_weather_region_out_of_map(shared):
    size = shared.weather_map_size
    with pytest.raises(cloudsky.SizeMismatchError) as e:
        shared.update_weather(weather(), region=(size - 4, 0))
    assert e.value.log_name == "CSK_LOG_ID_WEATHER_REGION_OUT_OF_MAP"
    assert isinstance(e.value, ValueError) and isinstance(e.value, cloudsky.CloudskyError)
    with pytest.raises(ValueError, match="region"):
        shared.update_weather(weather(), region=(-1, 0))
    with pytest.raises(ValueError, match="region"):
        shared.update_weather(weather(), region=(1, 2, 3))
    with pytest.raises(TypeError, match="region"):
        shared.update_weather(weather(), region=(1.5, 2))


def test_weather_bad_transition(shared):
    with pytest.raises(ValueError, match="transition_s"):
        shared.update_weather(weather(), transition_s=float("nan"))
    with pytest.raises(cloudsky.OutOfRangeError, match="transition"):
        shared.update_weather(weather(), transition_s=-1.0)


def test_unknown_setting_names():
    with pytest.raises(cloudsky.InvalidArgumentError, match="no setting named 'cloudyness'"):
        cloudsky.Renderer(8, 8, settings={"cloudyness": 1.0})
    with pytest.raises(cloudsky.InvalidArgumentError, match="no setting named 'nope'"):
        cloudsky.render(8, 8, settings={"nope": 1})


def test_unknown_setting_name_on_set(shared):
    with pytest.raises(cloudsky.InvalidArgumentError, match="no setting named 'colour'"):
        shared.set(colour=1)


def test_bad_setting_values(shared):
    before = shared.settings()
    with pytest.raises(cloudsky.OutOfRangeError, match="coverage") as e:
        shared.set(coverage=9.0)
    assert e.value.log_name == "CSK_LOG_ID_SETTING_OUT_OF_RANGE"
    with pytest.raises(cloudsky.OutOfRangeError) as e:
        shared.set(layer_bottom_m=5000.0, layer_top_m=4000.0)
    assert e.value.log_name == "CSK_LOG_ID_SETTING_INCONSISTENT"
    with pytest.raises(TypeError, match="jitter"):
        shared.set(jitter=True)
    with pytest.raises(ValueError, match="coverage"):
        shared.set(coverage=float("nan"))
    with pytest.raises(TypeError, match="coverage"):
        shared.set(coverage="lots")
    with pytest.raises(cloudsky.OutOfRangeError, match="seed"):
        shared.set(seed=-1)
    with pytest.raises(cloudsky.OutOfRangeError, match="settings"):
        cloudsky.Renderer(8, 8, settings={"coverage": -1})
    assert shared.settings() == before  # nothing changed


def test_bad_preset():
    with pytest.raises(cloudsky.InvalidArgumentError, match="preset: no preset named 'extreme'"):
        cloudsky.Renderer(8, 8, preset="extreme")
    with pytest.raises(TypeError, match="preset"):
        cloudsky.Renderer(8, 8, preset=3)


@pytest.mark.parametrize(
    "args, error, text",
    [
        ((0, 8), ValueError, "width"),
        ((8, 20000), ValueError, "height"),
        (("64", 8), TypeError, "width"),
        ((8.0, 8), TypeError, "width"),
        ((True, 8), TypeError, "width"),
    ],
)
def test_bad_sizes(args, error, text):
    with pytest.raises(error, match=text):
        cloudsky.Renderer(*args)


@pytest.mark.parametrize(
    "kwargs, error, text",
    [
        ({"camera": (0, float("nan"), 0)}, ValueError, r"camera\[1\]"),
        ({"camera": (0, 1)}, ValueError, "camera"),
        ({"camera": 5}, TypeError, "camera"),
        ({"yaw": "north"}, TypeError, "yaw"),
        ({"pitch": float("inf")}, ValueError, "pitch"),
        ({"fov": 0}, ValueError, "fov"),
        ({"fov": 180}, ValueError, "fov"),
        ({"sun": (10,)}, ValueError, "sun"),
        ({"time": float("nan")}, ValueError, "time"),
        ({"frames": 0}, ValueError, "frames"),
        ({"frames": 1.5}, TypeError, "frames"),
        ({"fps": 0}, ValueError, "fps"),
        ({"velocity": (0, 0, float("nan"))}, ValueError, "velocity"),
        ({"reset_history": "yes"}, TypeError, "reset_history"),
    ],
)
def test_bad_render_arguments(shared, kwargs, error, text):
    with pytest.raises(error, match=text):
        shared.render(**kwargs)


def test_still_renders_after_errors(shared):
    with pytest.raises(cloudsky.SizeMismatchError):
        shared.update_weather(weather(), region=(10_000, 0))
    assert np.isfinite(shared.render(time=2.0)).all()


def test_closed_renderer():
    r = make_renderer(width=8, height=8)
    with r:
        r.render()
    assert r.closed
    r.close()  # twice is fine
    for call in (
        lambda: r.render(),
        lambda: r.update_weather(weather()),
        lambda: r.set(coverage=0.5),
        lambda: r.settings(),
        lambda: r.timings(),
        lambda: r.weather_state(),
        lambda: r.memory_usage(),
        lambda: r.validation_messages(),
    ):
        with pytest.raises(cloudsky.RendererClosedError, match="closed") as e:
            call()
        assert e.value.result == "CSK_ERROR_INVALID_STATE"
    with pytest.raises(cloudsky.RendererClosedError):
        with r:
            pass
