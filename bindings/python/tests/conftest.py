"""Shared fixtures: small frames (64x36) so the suite runs in well under two minutes on
lavapipe. Every renderer here runs with the Khronos validation layer, and a test fails on
any validation message."""

import os
import pathlib

import pytest

import cloudsky

WIDTH, HEIGHT = 64, 36
# bindings/python/tests -> the checkout's root
ROOT = pathlib.Path(__file__).resolve().parents[3]


def make_renderer(**kwargs):
    kwargs.setdefault("validation", True)
    return cloudsky.Renderer(kwargs.pop("width", WIDTH), kwargs.pop("height", HEIGHT), **kwargs)


def assert_no_validation_messages(renderer):
    messages = renderer.validation_messages()
    assert messages == [], "validation layer: " + "\n".join(messages[:5])


@pytest.fixture(scope="session")
def shared():
    """One renderer for tests that change neither its weather nor its settings."""
    r = make_renderer()
    r.render()
    yield r
    assert_no_validation_messages(r)
    r.close()


@pytest.fixture
def fresh():
    """A renderer of the test's own (weather and settings changes)."""
    r = make_renderer()
    yield r
    assert_no_validation_messages(r)
    r.close()


@pytest.fixture(scope="session")
def sim():
    """cloudsky-sim of the checkout's build (or $CLOUDSKY_SIM)."""
    path = pathlib.Path(os.environ.get("CLOUDSKY_SIM", ROOT / "build" / "sample_sim" / "cloudsky-sim"))
    assert path.is_file(), f"{path} is missing: build the checkout first (scripts/build.sh) or set CLOUDSKY_SIM"
    return path
