"""Shared paths and helpers of the elude Python tests.

``../shared`` (real URDFs, Pinocchio reference data) sits beside the repository; tests that need it
skip with a message when it is absent. The ``elude`` command-line program used to compare outputs is
``$ELUDE_CLI`` or ``<repo>/target/release/elude`` (``run_tests.sh`` builds it).
"""

import os
import pathlib

import numpy as np
import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]
SHARED = REPO.parent / "shared"
CLI = pathlib.Path(os.environ.get("ELUDE_CLI", REPO / "target" / "release" / "elude"))

# The start of the arm7 servo example: elbow bent, tip in front of the base.
ARM7_Q0 = np.array([0.2, 0.6, 0.1, -1.4, 0.1, 0.9, 0.0])


def shared_file(*parts):
    """A file under ../shared, or skip the test when it is absent."""
    path = SHARED.joinpath(*parts)
    if not path.exists():
        pytest.skip(f"{path} not found (the shared folder is absent)")
    return path


def cli():
    """The elude command-line program, or skip when it is not built."""
    if not CLI.exists():
        pytest.skip(f"{CLI} not found: build it with `cargo build --release` or set ELUDE_CLI")
    return CLI
