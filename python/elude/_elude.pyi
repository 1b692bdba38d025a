"""Type stubs of elude's compiled module (arrays are float64 numpy arrays unless stated)."""

import os
import pathlib
from typing import Any, Callable, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

__version__: str

ArrayLike = npt.ArrayLike
Array = npt.NDArray[np.float64]
PathLike = Union[str, "os.PathLike[str]"]
#: An obstacle pose: a position (3,), a homogeneous matrix (4, 4) or a (position, rotation) pair.
ObstaclePose = Union[ArrayLike, Tuple[ArrayLike, ArrayLike]]

class Robot:
    """A serial chain from a root link to a tip link; joint vectors of shape (dof,)."""

    @staticmethod
    def from_urdf(
        path: PathLike,
        tip: str,
        root: Optional[str] = None,
        package_path: Optional[Union[PathLike, Sequence[PathLike]]] = None,
        srdf: Optional[PathLike] = None,
    ) -> "Robot":
        """``srdf``: its ``disable_collisions`` pairs are skipped by self-collision avoidance (link
        names checked against the URDF; ``ValueError`` otherwise)."""
    @staticmethod
    def builtin(name: str) -> "Robot":
        """``"planar_4r"``, ``"planar_<n>r"`` or ``"arm7"``."""
    @property
    def name(self) -> str: ...
    @property
    def dof(self) -> int: ...
    @property
    def joint_names(self) -> List[str]: ...
    @property
    def root_link(self) -> str: ...
    @property
    def tip_link(self) -> str: ...
    @property
    def limits(self) -> Tuple[Array, Array, Array]:
        """(lower, upper, velocity), each of shape (dof,) [rad, rad/s]."""
    @property
    def bodies(self) -> List[Dict[str, Any]]: ...
    @property
    def srdf_pairs(self) -> List[Tuple[str, str, str]]:
        """The SRDF's disabled pairs: (link1, link2, reason)."""
    def fk(self, q: ArrayLike) -> Tuple[Array, Array]:
        """(position (3,), rotation (3, 3)) of the tip in the base frame."""
    def jacobian(self, q: ArrayLike) -> Array:
        """Geometric Jacobian (6, dof): rows vx, vy, vz, wx, wy, wz."""
    def fk_batch(self, q: ArrayLike) -> Array:
        """Tip poses (m, 4, 4) of configurations Q (m, dof), equal to ``fk`` to the last bit."""

class PythonTerm:
    """An objective term written in Python (finite differences when derivatives are not given)."""

    weight: float
    name: str
    def __init__(
        self,
        value: Callable[[Array], float],
        gradient: Optional[Callable[[Array], ArrayLike]] = None,
        hessian: Optional[Callable[[Array], ArrayLike]] = None,
        weight: float = 1.0,
        name: str = "python",
    ) -> None: ...
    @property
    def has_gradient(self) -> bool: ...
    @property
    def has_hessian(self) -> bool: ...

class Output:
    """What one controller tick did."""

    @property
    def q(self) -> Array: ...
    @property
    def qd(self) -> Array: ...
    @property
    def qdd(self) -> Array: ...
    @property
    def status(self) -> str: ...
    @property
    def error(self) -> float: ...
    @property
    def orientation_error(self) -> float: ...
    @property
    def clearance(self) -> Optional[float]: ...
    @property
    def self_clearance(self) -> Optional[float]:
        """Exact smallest distance [m] between the arm's checked body pairs (``settings["self_collision"]``)."""
    @property
    def self_pair(self) -> Optional[str]:
        """The pair at ``self_clearance``: ``"link_a – link_b"``."""
    @property
    def limited(self) -> List[str]: ...
    @property
    def faults(self) -> List[str]:
        """``target_refused``, ``obstacle_stale``, ``collision``, ``self_collision``."""
    @property
    def iterations(self) -> int: ...
    @property
    def k(self) -> int: ...
    @property
    def t(self) -> float: ...

class Controller:
    """The per-tick controller (see ``help(elude.Controller)``)."""

    def __init__(
        self,
        robot: Robot,
        task: str = "pose",
        objective: Optional[Sequence[Union[Mapping[str, Any], PythonTerm]]] = None,
        obstacles: Optional[Sequence[Mapping[str, Any]]] = None,
        settings: Optional[Mapping[str, Any]] = None,
        q0: Optional[ArrayLike] = None,  # required: a start within the joint ranges
    ) -> None: ...
    def step(
        self,
        position: ArrayLike,
        rotation: Optional[ArrayLike] = None,
        obstacle_poses: Optional[
            Union[Sequence[Optional[ObstaclePose]], Mapping[str, ObstaclePose]]
        ] = None,
    ) -> Output: ...
    def set_obstacle_pose(
        self,
        obstacle: Union[int, str],
        position: ArrayLike,
        rotation: Optional[ArrayLike] = None,
        linear: Optional[ArrayLike] = None,
        angular: Optional[ArrayLike] = None,
    ) -> None: ...
    def reset(self, q: ArrayLike) -> None: ...
    @property
    def q(self) -> Array: ...
    @property
    def qd(self) -> Array: ...
    @property
    def tip(self) -> Tuple[Array, Array]: ...
    @property
    def dt(self) -> float: ...
    @property
    def ticks(self) -> int: ...
    @property
    def dof(self) -> int: ...
    @property
    def task(self) -> str: ...
    @property
    def obstacle_names(self) -> List[str]: ...
    @property
    def self_pairs(self) -> List[str]:
        """The checked link pairs, ``"link_a – link_b"`` (empty without ``settings["self_collision"]``)."""
    @property
    def limits(self) -> Tuple[Array, Array, Array]: ...
    @property
    def rate_limits(self) -> Tuple[Array, Array]: ...
    @property
    def objective(self) -> List[Tuple[str, float]]: ...

class Result:
    """A scenario run's record: K + 1 samples."""

    @property
    def summary(self) -> Dict[str, Any]: ...
    @property
    def t(self) -> Array: ...
    @property
    def q(self) -> Array: ...
    @property
    def x(self) -> Array: ...
    @property
    def xd(self) -> Array: ...
    @property
    def clearance(self) -> Array: ...
    @property
    def iterations(self) -> npt.NDArray[np.int64]: ...
    @property
    def status(self) -> List[str]: ...
    @property
    def limited(self) -> List[str]: ...

class Scenario:
    """A scenario file with its variants."""

    @staticmethod
    def load(path: PathLike) -> "Scenario": ...
    @staticmethod
    def builtin(name: str) -> "Scenario": ...
    @property
    def name(self) -> str: ...
    @property
    def variants(self) -> List[str]: ...
    @property
    def missing_robot(self) -> Optional[pathlib.Path]: ...
    def run(self, variant: Optional[str] = None) -> Result: ...

def suite() -> List[Scenario]:
    """The built-in scenarios."""

class IkSolution:
    """What ``ik`` found."""

    @property
    def q(self) -> Array: ...
    @property
    def solved(self) -> bool: ...
    @property
    def status(self) -> str: ...
    @property
    def position_error(self) -> float: ...
    @property
    def orientation_error(self) -> float: ...
    @property
    def attempts(self) -> int: ...
    @property
    def iterations(self) -> int: ...
    @property
    def elapsed_ms(self) -> float: ...

def ik(
    robot: Robot,
    position: ArrayLike,
    rotation: Optional[ArrayLike] = None,
    seed: Optional[ArrayLike] = None,
    timeout_ms: float = 5.0,
    tolerance: float = 1e-5,
) -> IkSolution:
    """One-shot inverse kinematics within the joint limits."""
