#!/usr/bin/env python3
"""TRAC-IK on the targets written by `cargo run --release --example ik_rate`.

Usage: PYTHON tracik_rate.py TARGETS.json RESULTS.json

Reads the arm (URDF, root and tip links), the tolerance, the time cap, the seed configuration and
the targets (position [m], rotation matrix rows, base frame) from TARGETS.json; solves each with
TRAC-IK (pytracik, solve type Speed) twice: with epsilon = the tolerance (TRAC-IK's own test: every
component of the twist error <= epsilon, so the error norms may reach sqrt(3) epsilon), and with
epsilon = tolerance / sqrt(3) (so that its solutions meet the norm test: position error and
orientation angle <= the tolerance). Writes RESULTS.json:
{"runs": [{"epsilon": e, "results": [{"q": [...] | null, "time_s": ...}, ...]}, ...]}, one entry per
target, the time being the wall time of the call; ik_rate checks every q with elude's forward
kinematics. Prints the solve rate and times as TRAC-IK reports them.
"""
import json
import statistics
import sys
import time

import numpy as np
import pytracik


def quaternion(r):
    """(x, y, z, w) of a rotation matrix (Shepperd's method, w >= 0)."""
    r = np.asarray(r, dtype=float)
    t = np.trace(r)
    if t > 0.0:
        s = 2.0 * np.sqrt(1.0 + t)
        q = [(r[2, 1] - r[1, 2]) / s, (r[0, 2] - r[2, 0]) / s, (r[1, 0] - r[0, 1]) / s, 0.25 * s]
    else:
        i = int(np.argmax(np.diag(r)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * np.sqrt(1.0 + r[i, i] - r[j, j] - r[k, k])
        q = [0.0, 0.0, 0.0, (r[k, j] - r[j, k]) / s]
        q[i] = 0.25 * s
        q[j] = (r[j, i] + r[i, j]) / s
        q[k] = (r[k, i] + r[i, k]) / s
    q = np.array(q)
    return q if q[3] >= 0.0 else -q


def main():
    if len(sys.argv) != 3:
        sys.exit("usage: tracik_rate.py TARGETS.json RESULTS.json")
    spec = json.load(open(sys.argv[1]))
    with open(spec["urdf"]) as f:
        urdf = f.read()
    runs = []
    for epsilon in (spec["tolerance"], spec["tolerance"] / np.sqrt(3.0)):
        runs.append({"epsilon": epsilon, "results": run(spec, urdf, epsilon)})
    with open(sys.argv[2], "w") as f:
        json.dump({"solver": "TRAC-IK (pytracik)", "runs": runs}, f)


def run(spec, urdf, epsilon):
    solver = pytracik.TRAC_IK(spec["root"], spec["tip"], urdf, spec["timeout_s"], epsilon, pytracik.SolveType.Speed)
    seed = np.array(spec["seed"], dtype=float)
    if pytracik.get_num_joints(solver) != len(seed):
        sys.exit(f"TRAC-IK sees {pytracik.get_num_joints(solver)} joints, the targets file {len(seed)}")
    # The binding's URDF reader may get limits wrong (it reads the Panda's as [0, 0]): the URDF's
    # limits from the targets file replace them; continuous joints keep TRAC-IK's own treatment.
    lower = np.array(pytracik.get_joint_lower_bounds(solver))
    upper = np.array(pytracik.get_joint_upper_bounds(solver))
    bounded = ~np.array(spec["continuous"], dtype=bool)
    want_lo, want_hi = np.array(spec["lower"]), np.array(spec["upper"])
    wrong = bounded & ((np.abs(lower - want_lo) > 1e-6) | (np.abs(upper - want_hi) > 1e-6))
    if wrong.any():
        lower[wrong], upper[wrong] = want_lo[wrong], want_hi[wrong]
        pytracik.set_joint_limits(solver, lower, upper)
        if epsilon == spec["tolerance"]:
            print(f"  TRAC-IK read the limits of joints {np.flatnonzero(wrong).tolist()} wrong; set to the URDF's", flush=True)
    results = []
    for t in spec["targets"]:
        x, y, z = t["position"]
        qx, qy, qz, qw = quaternion(t["rotation"])
        start = time.perf_counter()
        r = pytracik.ik(solver, seed, x, y, z, qx, qy, qz, qw)
        elapsed = time.perf_counter() - start
        results.append({"q": [float(v) for v in r[1:]] if r[0] >= 0 else None, "time_s": elapsed})
    times = sorted(r["time_s"] * 1e3 for r in results)
    solved = sum(r["q"] is not None for r in results)
    print(
        f"  TRAC-IK, epsilon {epsilon:.3g}: reports {100.0 * solved / len(results):.2f} % solved, "
        f"mean {statistics.fmean(times):.3f} ms, median {times[len(times) // 2]:.3f} ms, max {times[-1]:.3f} ms",
        flush=True,
    )
    return results

if __name__ == "__main__":
    main()
