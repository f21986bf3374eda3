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


def test_a_layer_with_a_map_of_its_own():
    """0.5.1: with layer_weather_maps=2 an update for layer 2 changes the upper deck alone;
    without a map of its own the layer is refused, naming the log ID."""
    decks = {"layer_bottom_m": 400, "layer_top_m": 1100, "layer2_bottom_m": 1800, "layer2_top_m": 3000,
             "layer2_coverage": 1.0, "layer2_type": 1.0, "jitter": "off", "temporal_pattern": 1}
    size = 512
    full = np.zeros((size, size, 4), np.uint8)
    full[..., 0] = 150
    full[..., 2] = 255
    empty = np.zeros_like(full)
    with make_renderer(settings=decks, layer_weather_maps=2) as r:
        r.update_weather(full)  # every map
        both = r.render(camera=(0.0, 1300.0, 0.0), pitch=0.0)
        r.update_weather(empty, layer=2)
        lower = r.render(camera=(0.0, 1300.0, 0.0), pitch=0.0)
        r.update_weather(empty, layer=1)
        none = r.render(camera=(0.0, 1300.0, 0.0), pitch=0.0)
        assert r.memory_usage()["gpu_weather_bytes"] >= 2 * 2 * size * size * 4
        assert_no_validation_messages(r)
    assert both[..., 3].mean() > lower[..., 3].mean() > 0.01, "layer 2's empty map took the lower deck too"
    assert none[..., 3].max() == 0.0
    with make_renderer(settings=decks) as r:
        r.update_weather(full, layer=1)  # layer 1 always has a map
        with pytest.raises(cloudsky.OutOfRangeError) as refused:
            r.update_weather(full, layer=2)
        assert refused.value.log_name == "CSK_LOG_ID_WEATHER_NO_LAYER_MAP"
    with pytest.raises(ValueError):
        make_renderer(layer_weather_maps=5)
