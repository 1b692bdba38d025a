"""Scenario runs from Python agree with the elude command-line program's summary.json, and the
recorded arrays agree with the summary."""

import json
import subprocess

import numpy as np
import pytest

import elude
from conftest import REPO, cli

# Wall-time fields differ from run to run; every other field is computed from the same trajectory.
TIMING = {"time_per_sample_median_us", "time_per_sample_p99_us", "time_per_sample_max_us"}


@pytest.mark.parametrize(
    "name, variant",
    [("arm7_pose_sphere", "avoid"), ("s64_moving_linear", "avoid"), ("s61_euclid_limited", "fast")],
)
def test_summary_equals_the_cli(tmp_path, name, variant):
    file = REPO / "scenarios" / f"{name}.toml"
    s = elude.Scenario.load(file)
    assert variant in s.variants
    result = s.run(variant)
    out = tmp_path / "out"
    subprocess.run(
        [str(cli()), "run", str(file), "--variant", variant, "--out", str(out)],
        check=True,
        capture_output=True,
    )
    expected = json.loads((out / variant / "summary.json").read_text())
    got = result.summary
    assert set(got) == set(expected)
    differ = {k: (got[k], expected[k]) for k in expected if k not in TIMING and got[k] != expected[k]}
    assert not differ, differ
    assert got["samples"] > 100


def test_result_arrays_agree_with_the_summary():
    s = elude.Scenario.builtin("arm7_pose_sphere")
    r = s.run("avoid")
    summary = r.summary
    k1 = summary["samples"] + 1
    n = 7
    assert r.t.shape == (k1,) and r.q.shape == (k1, n)
    assert r.x.shape == (k1, 6) and r.xd.shape == (k1, 6)
    assert r.clearance.shape == (k1,) and r.iterations.shape == (k1,)
    assert len(r.status) == k1 and len(r.limited) == k1
    assert r.status[0] == "start" and r.iterations[0] == 0
    assert np.allclose(np.diff(r.t), 0.001)
    assert np.nanmin(r.clearance) == summary["clearance_min"]
    assert r.iterations[1:].max() == summary["iterations_max"]
    counts = {st: r.status[1:].count(st) for st in set(r.status[1:])}
    assert counts == summary["statuses"]
    assert np.abs(r.x[:, :3] - r.xd[:, :3]).max() <= max(summary["ee_error_max"], summary["ee_error_initial"]) * (1 + 1e-12) * np.sqrt(3)
    # The reached tip equals forward kinematics of the recorded joints.
    robot = elude.Robot.builtin("arm7")
    T = robot.fk_batch(r.q)
    assert np.abs(T[:, :3, 3] - r.x[:, :3]).max() < 1e-12


def test_variants_and_suite():
    names = [s.name for s in elude.suite()]
    assert "s61_euclid_external" in names and "arm7_pose_sphere" in names
    s = elude.Scenario.builtin("arm7_pose_sphere")
    assert sorted(s.variants) == ["avoid", "no_avoid", "paper"]
    assert s.missing_robot is None
