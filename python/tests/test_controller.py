"""The per-tick controller from Python: a sphere moving through the arm's workspace, its pose given
every tick; commands within the joint limits; input faults reported."""

import numpy as np
import pytest

import elude
from conftest import ARM7_Q0

BALL = {
    "name": "ball",
    "shape": {"kind": "sphere", "r": 0.08},
    "pose": {"xyz": [0.25, -0.6, 0.9]},
    "constraints": [
        {
            "kind": "euclidean",
            "margin": 0.05,
            "weight": 0.01,
            "penalty": {"kind": "limited_internal", "h0": -0.2},
        }
    ],
}
SOLVER = {"jacobian": "reuse", "warm_start": "quadratic"}


def ball_position(k):
    """The sphere sweeps 1 m along y through the forearm's place in 3 s, dipping 15 cm, then stays."""
    s = min(k / 3000, 1.0)
    return np.array([0.35, -0.6 + 1.0 * s, 0.7 - 0.15 * np.sin(np.pi * s)])


def run_moving_sphere(avoid, geometry=None, ticks=3500):
    robot = elude.Robot.builtin("arm7")
    c = elude.Controller(
        robot,
        task="pose",
        objective=[{"kind": "min_displacement"}],
        obstacles=[BALL],
        settings={"avoid": avoid, "solver": SOLVER} | ({"geometry": geometry} if geometry else {}),
        q0=ARM7_Q0,
    )
    lower, upper, velocity = c.limits
    p0, R0 = c.tip
    q_prev = c.q
    rec = {"clearance": [], "error": [], "status": [], "faults": [], "step_ratio": 0.0, "outside": 0}
    for k in range(1, ticks + 1):
        o = c.step(p0, R0, obstacle_poses=[ball_position(k)])
        assert o.k == k and np.isclose(o.t, k * c.dt)
        assert np.array_equal(o.q, c.q)
        assert np.allclose(o.qd, (o.q - q_prev) / c.dt, rtol=1e-12, atol=1e-9)
        rec["step_ratio"] = max(rec["step_ratio"], np.max(np.abs(o.q - q_prev) / (velocity * c.dt)))
        rec["outside"] += int(np.any(o.q < lower) or np.any(o.q > upper))
        rec["clearance"].append(o.clearance)
        rec["error"].append(o.error if o.status == "converged" else np.nan)
        rec["status"].append(o.status)
        rec["faults"].extend(o.faults)
        q_prev = o.q
    return rec


@pytest.mark.parametrize("geometry", [None, "segments"])
def test_the_arm_avoids_a_moving_sphere_that_would_hit_it(geometry):
    """Default geometry: arm7's URDF collision bodies; "segments": capsules between joint origins."""
    free = run_moving_sphere(avoid=False, geometry=geometry)
    assert min(free["clearance"]) < -0.05, "without avoidance the sphere passes through the arm"
    rec = run_moving_sphere(avoid=True, geometry=geometry)
    # The margin (0.05 m, the paper's pseudo-distance convention) is no metric guarantee: no contact is.
    assert min(rec["clearance"]) > 0.0, f"clearance {min(rec['clearance'])} m"
    assert rec["faults"] == []
    assert rec["outside"] == 0 and rec["step_ratio"] <= 1 + 1e-9
    converged = rec["status"].count("converged")
    assert converged >= 0.99 * len(rec["status"]), {s: rec["status"].count(s) for s in set(rec["status"])}
    assert np.nanmax(rec["error"]) < 1e-5, "the tip holds its pose while the arm dodges"


def test_obstacle_pose_by_name_index_and_dict_and_stale_fault():
    robot = elude.Robot.builtin("arm7")
    c = elude.Controller(robot, obstacles=[BALL], settings={"solver": SOLVER}, q0=ARM7_Q0)
    assert c.obstacle_names == ["ball"]
    p0, R0 = c.tip
    far = [2.0, 2.0, 2.0]
    c.set_obstacle_pose("ball", far)
    c.set_obstacle_pose(0, far, np.eye(3), linear=[0.0, 0.0, 0.0])
    o = c.step(p0, R0, obstacle_poses={"ball": (np.array(far), np.eye(3))})
    assert o.faults == []
    T = np.eye(4)
    T[:3, 3] = far
    o = c.step(p0, obstacle_poses=[T])
    assert o.clearance > 2.0
    # Not updated for longer than the sensor timeout (0.1 s = 100 ticks): held and reported stale.
    for _ in range(150):
        o = c.step(p0)
    assert "obstacle_stale" in o.faults
    c.set_obstacle_pose("ball", far)
    o = c.step(p0)
    assert "obstacle_stale" not in o.faults


def test_position_tracking_on_a_moving_target_and_planar_tasks():
    robot = elude.Robot.builtin("arm7")
    c = elude.Controller(robot, task="position", settings={"solver": SOLVER}, q0=ARM7_Q0)
    p0, _ = c.tip
    worst = 0.0
    for k in range(1, 2001):
        w = 2 * np.pi * 0.5 * k * c.dt
        target = p0 + 0.05 * np.array([0.0, np.sin(w), 1 - np.cos(w)])
        o = c.step(target)
        p, _ = robot.fk(o.q)
        assert np.isclose(np.linalg.norm(p - target), o.error, rtol=1e-9, atol=1e-15)
        worst = max(worst, o.error)
    assert worst < 1e-5, worst
    planar = elude.Controller(
        elude.Robot.builtin("planar_4r"),
        task="planar",
        q0=[0.0, 0.3, 0.868, 1.646],
        settings={"limits": {"unbounded_velocity": True}},
    )
    p, _ = planar.tip
    o = planar.step(p[:2] + [0.0005, 0.0])
    assert o.status == "converged" and o.error < 1e-6


def test_a_bad_target_raises_and_leaves_the_controller_unchanged():
    robot = elude.Robot.builtin("arm7")
    c = elude.Controller(robot, q0=ARM7_Q0)
    p0, R0 = c.tip
    c.step(p0, R0)
    q, ticks = c.q.copy(), c.ticks
    mirrored = R0 @ np.diag([1.0, 1.0, -1.0])  # orthonormal, det = -1
    for position, rotation, message in [
        ([np.nan, 0.0, 0.0], R0, "expected finite values"),
        ([np.inf, 0.0, 0.0], R0, "expected finite values"),
        (p0, 2 * R0, "proper rotation"),
        (p0, mirrored, "proper rotation"),
    ]:
        with pytest.raises(ValueError, match=message):
            c.step(position, rotation)
        assert c.ticks == ticks and np.array_equal(c.q, q), "no tick was taken"
    o = c.step(p0, R0)
    assert o.faults == [] and o.status == "converged"


def test_refused_start_and_limit_settings():
    robot = elude.Robot.builtin("arm7")
    with pytest.raises(ValueError, match="q0: required"):
        elude.Controller(robot)
    with pytest.raises(ValueError, match=r"start q\[0\].*9.*range \[-2.96706, 2.96706\]"):
        elude.Controller(robot, q0=[9.0, 0.6, 0.1, -1.4, 0.1, 0.9, 0.0])
    with pytest.raises(ValueError, match=r"velocity_scale.*\(0, 1\]"):
        elude.Controller(robot, q0=ARM7_Q0, settings={"limits": {"velocity_scale": 1.5}})
    planar = elude.Robot.builtin("planar_4r")
    q4 = [0.0, 0.3, 0.868, 1.646]
    with pytest.raises(ValueError, match="no velocity limit for joint1"):
        elude.Controller(planar, task="planar", q0=q4)
    elude.Controller(planar, task="planar", q0=q4, settings={"limits": {"unbounded_velocity": True}})
    c = elude.Controller(robot, q0=ARM7_Q0, settings={"limits": {"acceleration": [15.0] * 7, "jerk": [7500.0] * 7}})
    acceleration, jerk = c.rate_limits
    assert np.all(acceleration == 15.0) and np.all(jerk == 7500.0)


def test_all_four_limits_hold_by_backward_differences():
    robot = elude.Robot.builtin("arm7")
    a = np.array([15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0])
    c = elude.Controller(robot, q0=ARM7_Q0, settings={"limits": {"acceleration": list(a), "jerk": list(500 * a)}})
    lower, upper, v = c.limits
    p0, R0 = c.tip
    qs = [ARM7_Q0] * 3
    for k in range(1500):
        target = p0 + (0.2 if k > 200 else 0.0) * np.array([0.0, 1.0, 0.0])  # a 0.2 m jump
        o = c.step(target, R0)
        qs.append(o.q)
        qd = (qs[-1] - qs[-2]) / c.dt
        qdd = (qd - (qs[-2] - qs[-3]) / c.dt) / c.dt
        qd1 = (qs[-2] - qs[-3]) / c.dt
        qdd1 = (qd1 - (qs[-3] - qs[-4]) / c.dt) / c.dt
        jerk = (qdd - qdd1) / c.dt
        assert np.all((lower <= o.q) & (o.q <= upper)), k
        assert np.all(np.abs(qd) <= v) and np.all(np.abs(qdd) <= a) and np.all(np.abs(jerk) <= 500 * a), k
        assert np.allclose(o.qdd, qdd, rtol=1e-9, atol=1e-6)
    assert o.status == "converged" and o.error < 1e-6, "the tip caught up with the jump"


def test_reset_and_repr():
    robot = elude.Robot.builtin("arm7")
    c = elude.Controller(robot, q0=ARM7_Q0)
    c.reset(np.zeros(7))
    assert np.array_equal(c.q, np.zeros(7)) and np.array_equal(c.qd, np.zeros(7))
    assert "pose" in repr(c) and c.task == "pose" and c.dof == 7
    assert c.objective == [("min_displacement", 1.0)]


@pytest.mark.parametrize("dt", [0.001, 0.004])
def test_settings_dt(dt):
    c = elude.Controller(elude.Robot.builtin("arm7"), settings={"dt": dt}, q0=ARM7_Q0)
    assert c.dt == dt
