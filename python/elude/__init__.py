"""elude: real-time path tracking for redundant robot arms with whole-body obstacle avoidance.

Python bindings of the elude Rust library (PyO3 + numpy). Arrays are float64 numpy arrays; lengths
in metres, angles in radians, times in seconds; poses in the robot's base (root link) frame.

* ``Robot``: a serial chain from URDF (``Robot.from_urdf``) or built in (``Robot.builtin``): ``fk``,
  ``jacobian``, ``fk_batch``, ``limits``.
* ``Controller``: the per-tick controller (call ``step`` once per tick, e.g. at 1 kHz): tracks a
  target pose within the joint limits while the whole arm avoids the obstacles.
* ``PythonTerm``: an objective term written in Python (slower; for prototyping).
* ``Scenario``, ``Result``, ``suite()``: scenario files run exactly as by ``elude run``.
* ``ik(robot, position, rotation=None, seed=None, timeout_ms=5.0, tolerance=1e-5)``: one-shot inverse
  kinematics within the joint limits.

Errors: ``ValueError`` for bad input (with the message of the ``elude`` command-line program),
``RuntimeError`` for an internal failure; no Rust panic reaches Python.
"""

from ._elude import (
    Controller,
    IkSolution,
    Output,
    PythonTerm,
    Result,
    Robot,
    Scenario,
    __version__,
    ik,
    suite,
)

__all__ = [
    "Controller",
    "IkSolution",
    "Output",
    "PythonTerm",
    "Result",
    "Robot",
    "Scenario",
    "suite",
    "ik",
    "__version__",
]
