"""Weather updates through numpy (csk_update_weather)."""

import numpy as np
import pytest

import cloudsky

from conftest import HEIGHT, WIDTH, assert_no_validation_messages, make_renderer


def test_zero_coverage_means_no_cloud(fresh):
    assert fresh.render()[..., 3].max() > 0.1
    size = fresh.weather_map_size
    fresh.update_weather(np.zeros((size, size, 4), np.float32))
    image = fresh.render(time=0.1, reset_history=True)
    assert image.shape == (HEIGHT, WIDTH, 4)
    assert image[..., 3].max() == 0.0
    state = fresh.weather_state()
    assert state["host_owned"] and state["updates_staged"] == 1 and state["updates_recorded"] == 1


def test_uint8_full_coverage_adds_cloud(fresh):
    size = fresh.weather_map_size
    before = fresh.render()[..., 3].mean()
    full = np.zeros((size, size, 4), np.uint8)
    full[..., 0] = 255  # coverage 1
    full[..., 2] = 255  # cumulus
    fresh.update_weather(full)
    after = fresh.render(time=0.1, reset_history=True)[..., 3].mean()
    assert after > before


def test_region_and_transition(fresh):
    fresh.render()
    patch = np.zeros((64, 32, 4), np.float32)
    patch[..., 2] = 0.5
    fresh.update_weather(patch, region=(100, 200), transition_s=10.0)
    fresh.render(time=1.0)
    state = fresh.weather_state()
    assert state["transition_running"] and 0.0 <= state["blend"] < 1.0
    assert state["transition_end_s"] > state["transition_start_s"]


def test_staging_full_raises_not_ready():
    """One frame in flight: the ring holds two whole-map updates; a third before a frame is
    CSK_NOT_READY, and changes nothing until a frame is rendered."""
    with make_renderer(frames_in_flight=1) as r:
        size = r.weather_map_size
        texels = np.zeros((size, size, 4), np.uint8)
        r.update_weather(texels)
        r.update_weather(texels)
        with pytest.raises(cloudsky.NotReadyError) as e:
            r.update_weather(texels)
        assert e.value.code == 1 and e.value.log_name == "CSK_LOG_ID_WEATHER_STAGING_FULL"
        assert r.weather_state()["updates_staged"] == 2
        r.render()
        r.update_weather(texels)
        assert_no_validation_messages(r)
