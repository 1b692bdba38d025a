"""A term written in Python changes what the controller does, in the way its value says, and agrees
with the built-in term it reproduces (with and without user derivatives)."""

import numpy as np

import elude
from conftest import ARM7_Q0

GOAL = 0.8  # the value the term pulls joint 3 towards [rad]


def pull(q):
    return 0.5 * (q[2] - GOAL) ** 2


def pull_gradient(q):
    g = np.zeros_like(q)
    g[2] = q[2] - GOAL
    return g


def pull_hessian(q):
    h = np.zeros((q.size, q.size))
    h[2, 2] = 1.0
    return h


def run(objective, ticks=600):
    """Holds the tip pose of ARM7_Q0 (one redundant degree of freedom left to the objective)."""
    c = elude.Controller(elude.Robot.builtin("arm7"), objective=objective, q0=ARM7_Q0)
    p0, R0 = c.tip
    qs, errors = [], []
    for _ in range(ticks):
        o = c.step(p0, R0)
        qs.append(o.q)
        errors.append(max(o.error, o.orientation_error))
    return np.array(qs), max(errors)


def test_a_python_term_moves_the_arm_in_its_null_space():
    still, err0 = run([{"kind": "min_displacement"}])
    assert np.abs(still - ARM7_Q0).max() < 1e-9, "without the term the arm stays at q0"
    moved, err1 = run([{"kind": "min_displacement"}, elude.PythonTerm(pull, weight=0.05)])
    assert err0 < 1e-6 and err1 < 1e-6, "the tip holds its pose in both runs"
    assert abs(moved[-1, 2] - GOAL) < 0.5 * abs(ARM7_Q0[2] - GOAL), (moved[-1, 2], ARM7_Q0[2])
    values = [pull(q) for q in moved]
    assert values[-1] < 0.25 * pull(ARM7_Q0)
    assert all(b <= a + 1e-12 for a, b in zip(values, values[1:])), "the pulled distance never grows"
    assert np.abs(moved[-1] - ARM7_Q0).max() > 0.1


def test_python_term_equals_the_built_in_posture_term():
    rest = ARM7_Q0.copy()
    rest[2] = GOAL
    weights = [0, 0, 1, 0, 0, 0, 0]
    base = [{"kind": "min_displacement"}]
    built_in, _ = run(base + [{"kind": "posture", "weight": 0.05, "weights": weights, "rest": list(rest)}], 300)
    finite_differences, _ = run(base + [elude.PythonTerm(pull, weight=0.05)], 300)
    given = elude.PythonTerm(pull, gradient=pull_gradient, hessian=pull_hessian, weight=0.05)
    assert given.has_gradient and given.has_hessian
    exact, _ = run(base + [given], 300)
    assert np.abs(exact - built_in).max() < 1e-12
    assert np.abs(finite_differences - built_in).max() < 1e-6
    assert np.abs(built_in[-1] - ARM7_Q0).max() > 0.01
