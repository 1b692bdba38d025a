"""Self-collision avoidance in the per-tick controller: the built-in arm7's tool would hit its base
on the motion of scenarios/arm7_self_sweep.toml; with ``settings["self_collision"]`` the exact
self-clearance stays positive, without avoidance (``avoid: False``, measured only) it goes negative.
The Panda's checked pairs honour its SRDF (../shared, skipped when absent); bad input raises
``ValueError``."""

import numpy as np
import pytest

import elude
from conftest import REPO, shared_file

# scenarios/arm7_self_sweep.toml: the hand comes down beside the base while a posture preference
# folds the tool into the base column.
Q0 = np.array([0.2, -1.2, 0.3, 1.9, 0.3, -1.0, 0.0])
FROM = np.array([-0.2637189436237628, -0.20768730913436143, 0.06601114128355312])
TO = np.array([-0.22487971752695635, 0.0, 0.04113216331844032])
REST = [0.0, -1.4, 0.0, 1.9, 0.0, -1.45, 0.0]
SELF = {
    "margin": 0.01,
    "weight": 10.0,
    "penalty": {"kind": "limited_internal", "h0": -0.1},
    # The wrist links 5 and 7 (with the tool) overlap by construction once joint 6 folds.
    "disabled": [["link5", "link7"], ["link5", "tool"]],
}
PANDA_SRDF = ("robots", "example-robot-data", "robots", "panda_description", "srdf", "panda.srdf")


def trapezoid(t, duration=2.0, accel=0.25, decel=0.25):
    """The scenario's line profile (elude::control::path::trapezoid): s(t) in [0, 1]."""
    ta, td = accel * duration, decel * duration
    vmax = 1.0 / (duration - 0.5 * (ta + td))
    if t < ta:
        return 0.5 * vmax / ta * t * t
    if t <= duration - td:
        return 0.5 * vmax * ta + vmax * (t - ta)
    if t < duration:
        return 1.0 - 0.5 * vmax / td * (duration - t) ** 2
    return 1.0


def sweep(avoid, ticks=2200):
    robot = elude.Robot.builtin("arm7")
    c = elude.Controller(
        robot,
        task="position",
        objective=[{"kind": "min_displacement"}, {"kind": "posture", "weight": 1.0, "rest": REST}],
        settings={"self_collision": SELF | {"avoid": avoid}},
        q0=Q0,
    )
    assert "link1 – link3" in c.self_pairs and "link5 – link7" not in c.self_pairs
    assert [name for name, _ in c.objective] == (
        ["min_displacement", "posture", "self_collision"] if avoid else ["min_displacement", "posture"]
    )
    rec = {"self_clearance": [], "pair": [], "error": [], "faults": set()}
    for k in range(1, ticks + 1):
        o = c.step(FROM + trapezoid(k * c.dt) * (TO - FROM))
        assert isinstance(o.self_clearance, float) and o.self_pair in c.self_pairs
        assert o.clearance is None
        rec["self_clearance"].append(o.self_clearance)
        rec["pair"].append(o.self_pair)
        rec["error"].append(o.error)
        rec["faults"].update(o.faults)
        assert ("self_collision" in o.faults) == (o.self_clearance < 0.0), f"tick {k}: {o}"
    return rec


def test_avoidance_keeps_arm7_clear_of_itself_and_it_collides_without():
    avoid = sweep(True)
    assert min(avoid["self_clearance"]) > 0.0
    assert max(avoid["error"]) <= 1e-6
    assert "self_collision" not in avoid["faults"]
    measured = sweep(False)
    worst = int(np.argmin(measured["self_clearance"]))
    assert measured["self_clearance"][worst] < 0.0
    assert measured["pair"][worst] == "base – tool"
    assert "self_collision" in measured["faults"]


def test_without_self_collision_settings_nothing_is_measured():
    c = elude.Controller(elude.Robot.builtin("arm7"), task="position", q0=Q0)
    o = c.step(FROM)
    assert o.self_clearance is None and o.self_pair is None and c.self_pairs == []


def test_panda_pairs_honour_the_srdf():
    urdf = shared_file("robots", "panda_collision.urdf")
    srdf = shared_file(*PANDA_SRDF)
    plain = elude.Robot.from_urdf(urdf, tip="panda_hand_tcp", root="panda_link0")
    robot = elude.Robot.from_urdf(urdf, tip="panda_hand_tcp", root="panda_link0", srdf=srdf)
    assert plain.srdf_pairs == [] and len(robot.srdf_pairs) > 10
    q0 = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]
    pairs = elude.Controller(robot, task="position", settings={"self_collision": {}}, q0=q0).self_pairs
    every = elude.Controller(plain, task="position", settings={"self_collision": {}}, q0=q0).self_pairs
    assert pairs and set(pairs) < set(every)
    disabled = {frozenset((a, b)) for a, b, _ in robot.srdf_pairs}
    for pair in pairs:
        assert frozenset(pair.split(" – ")) not in disabled, pair
    # Exactly the SRDF's pairs are gone (among the non-adjacent ones checked without it).
    assert {p for p in every if frozenset(p.split(" – ")) not in disabled} == set(pairs)
    c = elude.Controller(robot, task="position", settings={"self_collision": {}}, q0=q0)
    p0, _ = c.tip
    o = c.step(p0)
    assert o.self_clearance > 0.0 and o.self_pair in pairs


def test_bad_srdf_link_and_bad_settings_raise_value_error(tmp_path):
    urdf = REPO / "robots" / "arm7.urdf"
    bad = tmp_path / "bad.srdf"
    bad.write_text('<robot name="arm7"><disable_collisions link1="link1" link2="nowhere" reason="Never"/></robot>')
    with pytest.raises(ValueError, match="link 'nowhere' not found; valid: base, link1"):
        elude.Robot.from_urdf(urdf, tip="tool", srdf=bad)
    with pytest.raises(ValueError, match="cannot read"):
        elude.Robot.from_urdf(urdf, tip="tool", srdf=tmp_path / "missing.srdf")
    good = tmp_path / "good.srdf"
    good.write_text('<robot name="arm7"><disable_collisions link1="base" link2="tool" reason="Never"/></robot>')
    robot = elude.Robot.from_urdf(urdf, tip="tool", srdf=good)
    assert robot.srdf_pairs == [("base", "tool", "Never")]
    c = elude.Controller(robot, task="position", settings={"self_collision": {}}, q0=Q0)
    assert "base – tool" not in c.self_pairs and "base – link7" in c.self_pairs
    with pytest.raises(ValueError, match="unknown field `avoids`, expected one of `avoid`, `weight`"):
        elude.Controller(robot, settings={"self_collision": {"avoids": True}}, q0=Q0)
    with pytest.raises(ValueError, match="self_collision.margin = -0.1"):
        elude.Controller(robot, settings={"self_collision": {"margin": -0.1}}, q0=Q0)
