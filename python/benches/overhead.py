"""What a call through the Python bindings costs on top of the Rust call, measured side by side.

Alternates, 11 times, one repetition of the Rust baseline (``examples/binding_baseline.rs``: the same
scene and inputs, a separate process) with one repetition of the same calls through Python:

* ``Controller.step``: the built-in 7-joint arm, pose task, a sphere whose pose is given every tick
  (``obstacle_poses``), 5000 ticks per repetition; both sides must do the same corrections (checked);
* ``Robot.fk`` at one configuration (float64 numpy array in, position and rotation arrays out);
* ``Robot.fk_batch`` of 10 000 configurations against a Python loop over ``Robot.fk``, beside the
  Rust kernel alone on the same number of configurations (on one thread, and spread over threads as
  ``fk_batch`` does).

Each figure is the median over the 11 repetitions of the mean time per call in a repetition (the
spread is printed: the machine may be shared); a repetition's ``fk_batch`` figure is the median of
9 calls, and the speed-up is the median of the repetitions' ratios (loop / batch). The overheads
are also given between the fastest repetition of each side (the least disturbed cost of each).

    python python/benches/overhead.py [--json out.json]
"""

import argparse
import json
import os
import pathlib
import subprocess
import time

# numpy's OpenBLAS threads spin for a while after each matrix product (the inputs below are built
# with `@`), taking a core from the timed calls on a 2-core machine: one BLAS thread.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402

import elude  # noqa: E402

REPO = pathlib.Path(__file__).resolve().parents[2]
Q0 = np.array([0.2, 0.6, 0.1, -1.4, 0.1, 0.9, 0.0])
BALL = {
    "name": "ball",
    "shape": {"kind": "sphere", "r": 0.08},
    "pose": {"xyz": [0.25, -0.6, 0.9]},
    "constraints": [
        {"kind": "euclidean", "margin": 0.05, "weight": 0.01, "penalty": {"kind": "limited_internal", "h0": -0.2}}
    ],
}
SOLVER = {"jacobian": "reuse", "warm_start": "quadratic"}
TICKS, REPS, FK_CALLS, BATCH, BATCH_CALLS = 5000, 11, 200_000, 10_000, 9


def axis_angle_z(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def inputs(p0, r0):
    """The targets and sphere positions of the Rust baseline (examples/binding_baseline.rs)."""
    out = []
    for k in range(1, TICKS + 1):
        t = k * 0.001
        w = 2 * np.pi * 0.5 * t
        position = np.array([p0[0], p0[1] + 0.05 * np.sin(w), p0[2] + 0.05 * (1 - np.cos(w))])
        rotation = axis_angle_z(0.3 * np.sin(w)) @ r0
        s = min(t / 5.0, 1.0)
        ball = np.array([0.25, -0.6 + 1.0 * s, 0.9 - 0.15 * np.sin(np.pi * s)])
        out.append((position, rotation, [ball]))
    return out


def python_step():
    """One repetition: (ns per tick, total corrections)."""
    robot = elude.Robot.builtin("arm7")
    c = elude.Controller(robot, objective=[{"kind": "min_displacement"}], obstacles=[BALL], settings={"solver": SOLVER}, q0=Q0)
    p0, r0 = c.tip
    seq = inputs(p0, r0)
    total = 0
    step = c.step
    start = time.perf_counter_ns()
    for position, rotation, poses in seq:
        total += step(position, rotation, poses).iterations
    return (time.perf_counter_ns() - start) / TICKS, total


def python_fk():
    """One repetition: ns per call."""
    robot = elude.Robot.builtin("arm7")
    q = np.array([0.1, -0.2, 0.3, -1.0, 0.5, 0.2, -0.4])
    fk = robot.fk
    start = time.perf_counter_ns()
    for _ in range(FK_CALLS):
        fk(q)
    return (time.perf_counter_ns() - start) / FK_CALLS


def batch():
    robot = elude.Robot.builtin("arm7")
    lower, upper, _ = robot.limits
    Q = np.random.default_rng(0).uniform(lower, upper, size=(BATCH, 7))
    loop, batched = [], []
    for _ in range(REPS):
        # One batch call lasts about a millisecond, the loop tens: the batch's figure of a
        # repetition is the median of BATCH_CALLS calls, so that one preemption does not decide it.
        calls = []
        for _ in range(BATCH_CALLS):
            start = time.perf_counter_ns()
            T = robot.fk_batch(Q)
            calls.append(time.perf_counter_ns() - start)
        batched.append(float(np.median(calls)))
        start = time.perf_counter_ns()
        poses = [robot.fk(q) for q in Q]
        loop.append(time.perf_counter_ns() - start)
    assert all(np.array_equal(T[i, :3, 3], poses[i][0]) for i in range(0, BATCH, 997))
    return batched, loop


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", type=pathlib.Path, help="also write the figures to this file")
    args = parser.parse_args()
    subprocess.run(["cargo", "build", "--quiet", "--release", "--example", "binding_baseline"], cwd=REPO, check=True)
    binary = REPO / "target" / "release" / "examples" / "binding_baseline"
    rust_step, rust_fk, step_reps, fk_reps, rust_batch, rust_parallel = [], [], [], [], [], []
    for _ in range(REPS):
        out = subprocess.run([str(binary), "--reps", "1"], check=True, capture_output=True, text=True).stdout
        r = json.loads(out.strip().splitlines()[-1])
        rust_step.append(r["step_ns"])
        rust_fk.append(r["fk_ns"])
        rust_batch.append(r["batch_ns"])
        rust_parallel.append(r["batch_parallel_ns"])
        ns, iterations = python_step()
        if iterations != r["step_iterations"]:
            raise SystemExit(f"not the same work: Python {iterations} corrections, Rust {r['step_iterations']}")
        step_reps.append(ns)
        fk_reps.append(python_fk())
    rust = {
        "step_ns": float(np.median(rust_step)),
        "fk_ns": float(np.median(rust_fk)),
        "step_ns_reps": [round(v, 1) for v in rust_step],
        "fk_ns_reps": [round(v, 1) for v in rust_fk],
    }
    step_ns, fk_ns = float(np.median(step_reps)), float(np.median(fk_reps))
    overhead_step = float(np.median(np.array(step_reps) - np.array(rust_step)))
    overhead_fk = float(np.median(np.array(fk_reps) - np.array(rust_fk)))
    # The fastest repetition of each side: the least disturbed cost of each.
    fastest_step = min(step_reps) - min(rust_step)
    fastest_fk = min(fk_reps) - min(rust_fk)
    batch_reps, loop_reps = batch()
    batch_ns, loop_ns = float(np.median(batch_reps)), float(np.median(loop_reps))
    speedups = [lo / b for lo, b in zip(loop_reps, batch_reps)]
    figures = {
        "step_rust_ns": rust["step_ns"],
        "step_python_ns": step_ns,
        "step_overhead_ns": overhead_step,
        "fk_rust_ns": rust["fk_ns"],
        "fk_python_ns": fk_ns,
        "fk_overhead_ns": overhead_fk,
        "step_overhead_fastest_ns": fastest_step,
        "fk_overhead_fastest_ns": fastest_fk,
        "fk_batch_10000_ms": batch_ns / 1e6,
        "fk_loop_10000_ms": loop_ns / 1e6,
        "batch_speedup": float(np.median(speedups)),
        "batch_speedup_reps": speedups,
        "batch_rust_one_thread_10000_ms": float(np.median(rust_batch)) * BATCH / 1e6,
        "batch_rust_parallel_10000_ms": float(np.median(rust_parallel)) * BATCH / 1e6,
        "step_rust_reps_ns": rust["step_ns_reps"],
        "step_python_reps_ns": [round(v, 1) for v in step_reps],
        "fk_rust_reps_ns": rust["fk_ns_reps"],
        "fk_python_reps_ns": [round(v, 1) for v in fk_reps],
        "corrections": iterations,
        "load_average": os.getloadavg()[0],
    }
    print(f"{'call':<34} {'Rust':>10} {'Python':>10} {'overhead':>10}")
    print(f"{'Controller.step (arm7 + sphere)':<34} {rust['step_ns'] / 1e3:>8.2f}µs {step_ns / 1e3:>8.2f}µs {overhead_step / 1e3:>8.2f}µs")
    print(f"{'Robot.fk':<34} {rust['fk_ns'] / 1e3:>8.2f}µs {fk_ns / 1e3:>8.2f}µs {overhead_fk / 1e3:>8.2f}µs")
    print(
        f"fastest repetitions: step {min(rust_step) / 1e3:.2f} / {min(step_reps) / 1e3:.2f} µs "
        f"(overhead {fastest_step / 1e3:.2f} µs), fk {min(rust_fk) / 1e3:.3f} / {min(fk_reps) / 1e3:.3f} µs "
        f"(overhead {fastest_fk / 1e3:.2f} µs)"
    )
    print("per repetition [µs]:")
    print("  step Rust   " + " ".join(f"{v / 1e3:.2f}" for v in rust_step))
    print("  step Python " + " ".join(f"{v / 1e3:.2f}" for v in step_reps))
    print("  fk Rust     " + " ".join(f"{v / 1e3:.3f}" for v in rust_fk))
    print("  fk Python   " + " ".join(f"{v / 1e3:.3f}" for v in fk_reps))
    print(
        f"fk_batch of {BATCH}: {batch_ns / 1e6:.2f} ms; Python loop over fk: {loop_ns / 1e6:.2f} ms; "
        f"batch {np.median(speedups):.1f}x faster (median of the repetitions' ratios; "
        f"{min(speedups):.1f}-{max(speedups):.1f}x)"
    )
    print(
        f"  the Rust kernel alone on {BATCH}: {np.median(rust_batch) * BATCH / 1e6:.2f} ms on one thread, "
        f"{np.median(rust_parallel) * BATCH / 1e6:.2f} ms spread over threads (as fk_batch)"
    )
    print(f"(medians of {REPS} alternated repetitions; overhead: median of the per-repetition differences;")
    print(f" {TICKS} ticks per repetition, {iterations} corrections on both sides; load average {os.getloadavg()[0]:.2f})")
    if args.json:
        args.json.write_text(json.dumps(figures, indent=2))


if __name__ == "__main__":
    main()
