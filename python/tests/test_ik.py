"""One-shot inverse kinematics from Python: targets made by forward kinematics of seeded random
configurations are reached within the limits to the tolerance; bad input raises."""

import numpy as np
import pytest

import elude


@pytest.mark.parametrize("pose", [True, False])
def test_ik_reaches_reachable_targets_within_limits(pose):
    robot = elude.Robot.builtin("arm7")
    lower, upper, _ = robot.limits
    rng = np.random.default_rng(11)
    solved = 0
    for _ in range(30):
        q = rng.uniform(lower, upper)
        p, R = robot.fk(q)
        s = elude.ik(robot, p, R if pose else None, timeout_ms=20.0, tolerance=1e-6)
        assert s.q.shape == (7,) and np.all(s.q >= lower) and np.all(s.q <= upper)
        p2, R2 = robot.fk(s.q)
        assert np.isclose(np.linalg.norm(p2 - p), s.position_error, rtol=1e-6, atol=1e-12)
        if s.solved:
            solved += 1
            assert s.status == "solved" and s.position_error <= 1e-6
            if pose:
                assert s.orientation_error <= 1e-6 and np.abs(R2 - R).max() < 1e-5
        else:
            assert s.status == "not_found"
    assert solved >= 27, f"{solved} of 30 solved"


def test_ik_unreachable_and_bad_input():
    robot = elude.Robot.builtin("arm7")
    far = elude.ik(robot, [5.0, 0.0, 0.0], timeout_ms=2.0)
    assert not far.solved and far.status == "not_found" and far.position_error > 3.0
    with pytest.raises(ValueError, match="position: expected length 3"):
        elude.ik(robot, [0.1, 0.2])
    with pytest.raises(ValueError, match="seed: expected length 7"):
        elude.ik(robot, [0.3, 0.0, 0.5], seed=[0.0])
    with pytest.raises(ValueError, match="timeout_ms"):
        elude.ik(robot, [0.3, 0.0, 0.5], timeout_ms=0.0)
    with pytest.raises(ValueError, match="position\\[0\\] = NaN"):
        elude.ik(robot, [np.nan, 0.0, 0.5])
    with pytest.raises(ValueError):
        elude.ik(robot, [0.3, 0.0, 0.5], rotation=2 * np.eye(3))
    with pytest.raises(ValueError):
        elude.ik(robot, [0.3, 0.0, 0.5], tolerance=-1.0)
