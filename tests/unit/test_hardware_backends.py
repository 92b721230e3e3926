"""Backends refuse bad set-ups by name: a missing robot library, bad twin or gain parameters."""
import sys

import pytest

from torch_proxpi.hardware.backend import ConnectionFailed
from torch_proxpi.hardware.franky_backend import FrankyBackend
from torch_proxpi.hardware.twin import MujocoTwinBackend


def test_the_real_robot_backend_names_the_package_it_misses(monkeypatch):
    monkeypatch.setitem(sys.modules, "franky", None)  # as if franky-control were not installed
    with pytest.raises(ConnectionFailed, match=r"franky-control package: pip install 'torch-proxpi\[robot\]'"):
        FrankyBackend("172.16.0.2").connect()


def test_bad_gains_and_twin_parameters_are_named():
    with pytest.raises(ValueError, match="stiffness: expected 7 finite gains >= 0"):
        FrankyBackend("172.16.0.2", stiffness=[600.0] * 6)
    with pytest.raises(ValueError, match="noise_q: expected a finite number >= 0, got nan"):
        MujocoTwinBackend(noise_q=float("nan"))
    with pytest.raises(ValueError, match="initial_q: expected 7 joint positions"):
        MujocoTwinBackend(initial_q=[0.0] * 6)
