"""Type stubs of the extension module ``amble._amble`` (re-exported as ``amble``)."""

import os
from typing import Any, Dict, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

_Path = Union[str, "os.PathLike[str]"]
_Point = Sequence[float]
_Width = Union[float, Sequence[float]]

TRAJECTORY_COLUMNS: Tuple[str, ...]
"""Columns of ``simulate``'s trajectory, those of ``trajectory.csv``:
step, t, x, y, theta, kappa, v, a, s, s_d, s_dd, s_ddd, d, d_d, d_dd, d_ddd,
clearance."""

PLAN_COLUMNS: Tuple[str, ...]
"""Columns of ``Plan.trajectory``: t, x, y, heading, v, a, kappa."""

class AmbleError(Exception):
    """Base class of every error Amble raises; the message is the Rust
    error's (file, field, line)."""

class ScenarioError(AmbleError):
    """A scenario file does not load (file, element or field, line)."""

class DeviceError(AmbleError):
    """A device profile or URDF does not load (file and field)."""

class ConfigError(AmbleError):
    """A planner configuration does not load or holds a bad value."""

class WorldError(AmbleError):
    """``World()`` refused a value (``path[3].x``, ``obstacles[1].radius``)."""

class PlanError(AmbleError):
    """The planner refused the state (a NaN or out-of-range field, named)."""

class Scenario:
    """A loaded CommonRoad XML or walkway TOML scenario."""

    @property
    def name(self) -> str:
        """The scenario's name."""
    @property
    def format(self) -> str:
        """``"commonroad"`` or ``"walkway"``."""
    @property
    def path(self) -> str:
        """The file it was loaded from."""
    @property
    def obstacles(self) -> int:
        """Number of obstacles in the world."""
    @property
    def path_length(self) -> float:
        """Length of the reference path, m."""

def load_scenario(path: _Path) -> Scenario:
    """Loads CommonRoad XML (2020a, 2018a/b) or walkway TOML; raises
    ``ScenarioError`` naming the file, element or field, and line."""

def simulate(
    scenario: Scenario,
    method: str = "proposed",
    device: Optional[str] = None,
    config: Optional[_Path] = None,
    *,
    replan: int = 1,
    max_steps: Optional[int] = None,
) -> Tuple[Dict[str, Any], npt.NDArray[np.float64]]:
    """Runs ``scenario`` in closed loop; returns the dict of
    ``metrics.json`` and the trajectory (columns ``TRAJECTORY_COLUMNS``).

    ``device``: ``None`` (walker for a walkway, car for CommonRoad),
    ``"walker"``, ``"car"`` or a profile/URDF path."""

class World:
    """A checked world: reference path, corridor widths, obstacles at ``t``.

    Obstacles are dicts: ``{"circle": r, "position": [x, y]}`` (static),
    with ``"velocity": [vx, vy]`` (moving, optionally ``"covariance"``),
    ``{"circle": r, "trajectory": [[t, x, y], ...]}`` (predicted), or
    ``{"polygon": [[x, y], ...]}`` (static); each may have a ``"label"``."""

    def __init__(
        self,
        path: Sequence[_Point],
        left: _Width,
        right: _Width,
        obstacles: Optional[Sequence[Mapping[str, Any]]] = None,
        *,
        t: float = 0.0,
    ) -> None: ...
    @property
    def length(self) -> float:
        """Length of the reference path, m."""
    @property
    def obstacles(self) -> int:
        """Number of obstacles."""

class Plan:
    """The outcome of ``Planner.plan``."""

    @property
    def status(self) -> str:
        """``"ok"`` or ``"emergency"``."""
    @property
    def mode(self) -> str:
        """``"continued"`` or ``"reinitialised"``."""
    @property
    def reason(self) -> Optional[str]:
        """Why the cycle was re-initialised (``None`` when it continued)."""
    @property
    def candidates(self) -> int:
        """Candidates generated this cycle."""
    @property
    def feasible(self) -> int:
        """Candidates that passed every feasibility check."""
    @property
    def trajectory(self) -> npt.NDArray[np.float64]:
        """One row per sample, columns ``PLAN_COLUMNS``."""

class Planner:
    """A planner that keeps its previous plan between calls."""

    def __init__(
        self,
        method: str = "proposed",
        device: str = "walker",
        config: Optional[_Path] = None,
    ) -> None: ...
    @property
    def method(self) -> str:
        """The method's name."""
    def plan(
        self,
        world: World,
        *,
        t: float,
        x: float,
        y: float,
        heading: float,
        speed: float = 0.0,
        accel: float = 0.0,
    ) -> Plan:
        """One planning cycle from the measured state on ``world``."""
    def reset(self) -> None:
        """Forgets the previous plan."""

