"""Shared fixtures: the repository's data files and the Rust reference."""

import json
import pathlib

import numpy as np
import pytest
from hypothesis import settings

import gic

# Reproducible property tests that leave no example database behind.
settings.register_profile("gic", derandomize=True, database=None)
settings.load_profile("gic")

HERE = pathlib.Path(__file__).resolve().parent
REPO = HERE.parents[1]
DATA = REPO / "tests" / "data"
REFERENCE = HERE / "data" / "rust_reference.json"


@pytest.fixture(scope="session")
def reference():
    """The fixture written by `cargo run --release --example python_fixture`."""
    with open(REFERENCE) as f:
        return json.load(f)


@pytest.fixture(scope="session")
def panda_xml():
    return (DATA / "panda.urdf").read_text()


@pytest.fixture(scope="session")
def ur5e_urdf_path():
    return DATA / "ur5e_dh.urdf"


def paper_gains():
    """K_p = K_R = K_b = K_ψ = 100 I, K_d = 50 I (REFERENCE §5), as matrices."""
    return np.eye(3) * 100.0, np.eye(3) * 100.0, np.eye(6) * 50.0


def laws():
    kp, kr, kd = paper_gains()
    return {
        "gic1": gic.Controller.lie_group(kp, kr, kd),
        "gic2": gic.Controller.lie_algebra(kp, kr, kd),
        "gic2_exact": gic.Controller.lie_algebra_exact(kp, kr, kd),
    }
