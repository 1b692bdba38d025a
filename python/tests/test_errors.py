"""Bad input raises ValueError with the message of the elude command-line program; a Python
exception inside a term reaches the caller; nothing panics."""

import subprocess

import numpy as np
import pytest

import elude
from conftest import ARM7_Q0, REPO, cli

ARM7_URDF = REPO / "robots" / "arm7.urdf"
PANDA_Q0 = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]


def cli_error(*args):
    """The message `elude` prints after `error: ` (exit status 1)."""
    p = subprocess.run([str(cli()), *map(str, args)], capture_output=True, text=True)
    assert p.returncode == 1, p
    line = p.stderr.strip()
    assert line.startswith("error: "), line
    return line[len("error: ") :]


def test_unknown_tip_link_same_message_as_the_cli():
    with pytest.raises(ValueError) as e:
        elude.Robot.from_urdf(ARM7_URDF, "no_such_link")
    assert str(e.value) == cli_error("fk", ARM7_URDF, "--tip", "no_such_link", "--q", "0,0,0,0,0,0,0")
    assert "tool" in str(e.value), "the message lists the valid links"


def test_missing_file_same_message_as_the_cli(tmp_path):
    missing = tmp_path / "missing.urdf"
    with pytest.raises(ValueError) as e:
        elude.Robot.from_urdf(missing, "tool")
    assert str(e.value) == cli_error("fk", missing, "--tip", "tool", "--q", "0")
    with pytest.raises(ValueError) as e:
        elude.Scenario.load(tmp_path / "missing.toml")
    assert str(e.value) == cli_error("run", tmp_path / "missing.toml")


def test_malformed_scenario_same_message_as_the_cli(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('name = "bad"\ndt = 0.001\nq0 = [0.0]\nunknown_field = 1\n')
    with pytest.raises(ValueError) as e:
        elude.Scenario.load(bad).run()
    message = cli_error("run", bad, "--out", tmp_path / "out")
    assert message == str(e.value).strip()
    assert "unknown_field" in str(e.value)


def test_unknown_variant_and_scenario_list_the_valid_ones():
    s = elude.Scenario.builtin("arm7_pose_sphere")
    with pytest.raises(ValueError, match="variant 'nope' not found; valid: avoid"):
        s.run("nope")
    with pytest.raises(ValueError, match="scenario 'nope' not found; valid: s61_euclid_external"):
        elude.Scenario.builtin("nope")
    with pytest.raises(ValueError, match="arm7"):
        elude.Robot.builtin("nope")


def test_wrong_lengths_and_non_finite_joints():
    r = elude.Robot.builtin("arm7")
    with pytest.raises(ValueError, match="q: expected length 7, got 3"):
        r.fk([0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match=r"q\[2\] = NaN: a finite number"):
        r.fk([0.0, 0.0, np.nan, 0.0, 0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="q: expected length 7"):
        r.jacobian(np.zeros(8))
    with pytest.raises(ValueError, match=r"Q: expected shape \(m, 7\)"):
        r.fk_batch(np.zeros((4, 6)))
    with pytest.raises(ValueError, match="finite"):
        r.fk_batch(np.full((2, 7), np.inf))
    with pytest.raises(ValueError, match="not an array of numbers"):
        r.fk(["a"] * 7)
    with pytest.raises(ValueError, match="expected a 1-D array"):
        r.fk(np.zeros((7, 1)))


def test_controller_configuration_errors():
    r = elude.Robot.builtin("arm7")
    with pytest.raises(ValueError, match="unknown variant `joint`, expected one of `planar`, `position`, `pose`"):
        elude.Controller(r, task="joint", q0=ARM7_Q0)
    with pytest.raises(ValueError, match="objective\\[0\\].*unknown variant `bogus`.*min_displacement"):
        elude.Controller(r, objective=[{"kind": "bogus"}], q0=ARM7_Q0)
    with pytest.raises(ValueError, match=r"objective\[0\].mu has 3 values; the robot has 7 joints"):
        elude.Controller(r, objective=[{"kind": "min_displacement", "mu": [1, 2, 3]}], q0=ARM7_Q0)
    with pytest.raises(ValueError, match="settings: unknown field `dtt`, expected one of `dt`"):
        elude.Controller(r, settings={"dtt": 0.001}, q0=ARM7_Q0)
    with pytest.raises(ValueError, match="dt = -1: a finite tick period > 0"):
        elude.Controller(r, settings={"dt": -1.0}, q0=ARM7_Q0)
    with pytest.raises(ValueError, match="eta"):
        elude.Controller(r, settings={"solver": {"eta": 3.0}}, q0=ARM7_Q0)
    with pytest.raises(ValueError, match="q0: expected length 7, got 2"):
        elude.Controller(r, q0=[0.0, 0.0])
    with pytest.raises(ValueError, match="q0: q\\[0\\] = inf"):
        elude.Controller(r, q0=[np.inf] + [0.0] * 6)
    with pytest.raises(ValueError, match="obstacles.*unknown field `radius`"):
        elude.Controller(r, obstacles=[{"shape": {"kind": "sphere", "radius": 0.1}}], q0=ARM7_Q0)


def test_controller_step_errors():
    r = elude.Robot.builtin("arm7")
    ball = {"name": "ball", "shape": {"kind": "sphere", "r": 0.05}, "pose": {"xyz": [1.0, 1.0, 1.0]}}
    c = elude.Controller(r, obstacles=[ball], q0=ARM7_Q0)
    p0, R0 = c.tip
    with pytest.raises(ValueError, match="position: expected length 3, got 2"):
        c.step(p0[:2])
    with pytest.raises(ValueError, match=r"rotation: expected shape \(3, 3\)"):
        c.step(p0, np.eye(4))
    with pytest.raises(ValueError, match="obstacle 'rock' not found; valid: ball"):
        c.set_obstacle_pose("rock", [0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="obstacle index = 3: an index in 0..1"):
        c.set_obstacle_pose(3, [0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="pose of obstacle 'ball'"):
        c.set_obstacle_pose("ball", [0.0, 0.0, 0.0], 2 * np.eye(3))
    with pytest.raises(ValueError, match="obstacle position\\[1\\] = NaN"):
        c.step(p0, obstacle_poses=[[0.0, np.nan, 0.0]])
    with pytest.raises(ValueError, match="one entry per obstacle"):
        c.step(p0, obstacle_poses=[[0, 0, 0], [1, 1, 1]])
    # The controller still works after refused input.
    assert c.step(p0, R0).status == "converged"


def test_obstacles_need_link_radii_on_urdfs_without_them():
    from conftest import shared_file

    urdf = shared_file("robots", "panda.urdf")
    r = elude.Robot.from_urdf(urdf, "panda_hand_tcp", root="panda_link0")
    ball = {"shape": {"kind": "sphere", "r": 0.05}, "pose": {"xyz": [1.0, 1.0, 1.0]}}
    with pytest.raises(ValueError, match="no collision radius for link"):
        elude.Controller(r, obstacles=[ball], q0=PANDA_Q0)
    elude.Controller(r, obstacles=[ball], settings={"link_radius": 0.06}, q0=PANDA_Q0)


def test_python_exceptions_inside_a_term_reach_the_caller():
    r = elude.Robot.builtin("arm7")

    class Boom(Exception):
        pass

    calls = []

    def value(q):
        calls.append(1)
        if len(calls) > 3:
            raise Boom("term failed")
        return float(q @ q)

    c = elude.Controller(r, objective=[{"kind": "min_displacement"}, elude.PythonTerm(value, weight=1e-3)], q0=ARM7_Q0)
    p0, R0 = c.tip
    with pytest.raises(Boom, match="term failed"):
        for _ in range(5):
            c.step(p0, R0)
    with pytest.raises(ValueError, match="must be callable"):
        elude.PythonTerm(3.0)
    with pytest.raises(ValueError, match="weight = NaN: a finite number"):
        elude.PythonTerm(lambda q: 0.0, weight=float("nan"))
    bad_gradient = elude.PythonTerm(lambda q: 0.0, gradient=lambda q: np.zeros(3))
    c = elude.Controller(r, objective=[{"kind": "min_displacement"}, bad_gradient], q0=ARM7_Q0)
    with pytest.raises(ValueError, match=r"gradient: expected shape \(7,\)"):
        c.step(p0, R0)
