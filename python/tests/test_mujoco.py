"""The MuJoCo client (examples/mujoco_panda.py): elude's controller drives a simulated Panda at
1 kHz around a moving sphere; MuJoCo's own contact detection, joint sensors and body poses are
checked. Slow (two 3.5 s simulations, a few seconds each)."""

import importlib.util
import pathlib

import numpy as np
import pytest

from conftest import shared_file

mujoco = pytest.importorskip("mujoco")
EXAMPLE = pathlib.Path(__file__).resolve().parents[1] / "examples" / "mujoco_panda.py"


def example():
    spec = importlib.util.spec_from_file_location("mujoco_panda", EXAMPLE)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.slow
def test_mujoco_panda_avoids_the_sphere_within_limits_and_reaches_the_target(tmp_path):
    shared = shared_file("robots", "panda.urdf").parents[1]
    m = example()
    plot = tmp_path / "panda.png"
    r = m.simulate(3.5, avoid=True, shared=shared, plot=plot)
    assert r["contact_steps"] == 0, "MuJoCo detected arm-sphere contact"
    assert r["mujoco_distance_min"] > 0.0
    assert r["elude_clearance_min"] > 0.0
    assert r["joint_limit_excess_max"] < 0.0, "a joint sensor read a value outside the URDF limits"
    assert r["tip_error_final"] <= m.TIP_TOLERANCE, r["tip_error_final"]
    assert r["tip_angle_final"] <= m.TIP_ANGLE_TOLERANCE, r["tip_angle_final"]
    assert r["statuses"] == {"converged": 3500}, r["statuses"]
    q = r["record"]["q_sensor"]
    assert q.shape == (3500, 7) and np.all(np.isfinite(q))
    try:
        import matplotlib  # noqa: F401

        assert plot.stat().st_size > 10_000
    except ImportError:
        pass


@pytest.mark.slow
def test_without_avoidance_mujoco_reports_the_collision():
    shared = shared_file("robots", "panda.urdf").parents[1]
    r = example().simulate(3.5, avoid=False, shared=shared)
    assert r["contact_steps"] > 100
    assert r["mujoco_distance_min"] < 0.0
