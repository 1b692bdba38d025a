"""Forward kinematics and Jacobians: against Pinocchio's reference data (../shared/reference, to
1e-12), against finite differences, and the batch form against the single one."""

import json

import numpy as np
import pytest

import elude
from conftest import SHARED, shared_file

TOL = 1e-12


@pytest.mark.parametrize("robot", ["panda", "ur5", "kinova"])
def test_fk_and_jacobian_match_pinocchio(robot):
    data = json.loads(shared_file("reference", f"{robot}_fk.json").read_text())
    r = elude.Robot.from_urdf(SHARED / data["urdf"], data["tip_link"], root=data["root_link"])
    assert r.dof == data["dof"]
    assert r.joint_names == data["joint_names"]
    samples = data["samples"]
    assert len(samples) == 200
    Q = np.array([s["q"] for s in samples])
    T = r.fk_batch(Q)
    worst = {"position": 0.0, "rotation": 0.0, "jacobian": 0.0}
    for i, s in enumerate(samples):
        p, R = r.fk(np.array(s["q"]))
        J = r.jacobian(s["q"])
        assert p.shape == (3,) and R.shape == (3, 3) and J.shape == (6, r.dof)
        worst["position"] = max(worst["position"], np.abs(p - s["position"]).max())
        worst["rotation"] = max(worst["rotation"], np.abs(R - np.array(s["rotation"])).max())
        worst["jacobian"] = max(worst["jacobian"], np.abs(J - np.array(s["jacobian"])).max())
        # The batch form computes the same kernels: equal to the last bit.
        assert np.array_equal(T[i, :3, 3], p) and np.array_equal(T[i, :3, :3], R), f"sample {i}"
        assert np.array_equal(T[i, 3], [0.0, 0.0, 0.0, 1.0])
    for what, err in worst.items():
        assert err <= TOL, f"{robot}: largest {what} difference {err:e} > {TOL:e}"


@pytest.mark.parametrize("name", ["planar_4r", "arm7"])
def test_jacobian_equals_finite_differences_of_fk(name):
    r = elude.Robot.builtin(name)
    rng = np.random.default_rng(3)
    lower, upper, _ = r.limits
    h = 1e-6
    for _ in range(50):
        q = rng.uniform(np.maximum(lower, -3), np.minimum(upper, 3))
        J = r.jacobian(q)
        p0, R0 = r.fk(q)
        for k in range(r.dof):
            dq = np.zeros(r.dof)
            dq[k] = h
            pp, Rp = r.fk(q + dq)
            pm, Rm = r.fk(q - dq)
            v = (pp - pm) / (2 * h)
            W = (Rp - Rm) / (2 * h) @ R0.T  # the skew matrix [w]x
            w = 0.5 * np.array([W[2, 1] - W[1, 2], W[0, 2] - W[2, 0], W[1, 0] - W[0, 1]])
            assert np.abs(J[:3, k] - v).max() < 1e-8
            assert np.abs(J[3:, k] - w).max() < 1e-8


def test_fk_returns_a_rotation_and_accepts_lists_and_integer_arrays():
    r = elude.Robot.builtin("arm7")
    q = [0.1, -0.2, 0.3, -1.0, 0.5, 0.2, -0.4]
    p, R = r.fk(q)
    assert np.allclose(R @ R.T, np.eye(3), atol=1e-14) and np.isclose(np.linalg.det(R), 1.0)
    p2, R2 = r.fk(np.array(q, dtype=np.float64))
    assert np.array_equal(p, p2) and np.array_equal(R, R2)
    p3, _ = r.fk(np.zeros(7, dtype=np.int64))
    assert np.array_equal(p3, r.fk(np.zeros(7))[0])
    # A non-contiguous view is read correctly.
    Q = np.zeros((7, 3))
    Q[:, 1] = q
    assert np.array_equal(r.fk(Q[:, 1])[0], p)


def test_limits_and_names():
    r = elude.Robot.builtin("arm7")
    lower, upper, velocity = r.limits
    assert lower.shape == upper.shape == velocity.shape == (7,)
    assert np.all(lower < upper) and np.all(velocity > 0)
    assert r.joint_names == [f"joint{i}" for i in range(1, 8)]
    assert r.root_link == "base" and r.tip_link == "tool"


def test_package_path_loads_the_collision_meshes():
    urdf = shared_file("robots", "panda.urdf")
    plain = elude.Robot.from_urdf(urdf, "panda_hand_tcp", root="panda_link0")
    assert plain.bodies == []
    r = elude.Robot.from_urdf(urdf, "panda_hand_tcp", root="panda_link0", package_path=SHARED / "robots")
    kinds = {b["kind"] for b in r.bodies}
    links = {b["link"] for b in r.bodies}
    assert kinds == {"mesh"}, kinds
    assert {f"panda_link{i}" for i in range(8)} <= links, links
    assert all(b["volume"] > 0 for b in r.bodies)


def test_fortran_ordered_and_strided_inputs_are_read_in_c_order():
    r = elude.Robot.builtin("arm7")
    Q = np.random.default_rng(5).uniform(-2.0, 2.0, size=(3000, 7))
    T = r.fk_batch(Q)
    for other in (np.asfortranarray(Q), np.repeat(Q, 2, axis=0)[::2], np.hstack([Q, Q])[:, :7]):
        assert np.array_equal(r.fk_batch(other), T)
    # A transposed rotation (a Fortran-ordered view) is the transpose, not the memory as it lies.
    q0 = np.array([0.2, 0.6, 0.1, -1.4, 0.1, 0.9, 0.0])
    p, R = r.fk(q0)
    a = elude.Controller(r, q0=q0).step(p, np.ascontiguousarray(R.T))
    b = elude.Controller(r, q0=q0).step(p, R.T)
    assert np.array_equal(a.q, b.q) and not np.array_equal(a.q, q0)
