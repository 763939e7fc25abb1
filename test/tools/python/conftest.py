"""Shared fixtures of the Python package's tests (tools/python). CTest runs each *_test.py with
PYTHONPATH pointing at the built package (build/python) and ARMSCYE_DRESS at armscye-dress."""

import os

import numpy as np
import pytest

import armscye


@pytest.fixture
def posture():
    """A bent arm (psi about 100 deg), shoulder at the origin [m]."""
    return armscye.ArmPosture(np.zeros(3), np.array([0.253, 0.0, 0.0]),
                              np.array([0.253 + 0.264 * np.cos(np.radians(80)),
                                        0.264 * np.sin(np.radians(80)), 0.0]))


@pytest.fixture
def source_dir():
    return armscye.SOURCE_DIR


def short_scenario(duration_s=1.0, **overrides):
    """The default scenario cut short (a timeout label after duration_s): cheap episodes."""
    keys = armscye.default_scenario_dict()
    keys["limits"] = {"duration_s": duration_s, "start_delay_s": 0.3, "settle_max_s": 1.0}
    keys.update(overrides)
    return keys


def dress_binary():
    path = os.environ.get("ARMSCYE_DRESS", "")
    return path if path and os.access(path, os.X_OK) else None
