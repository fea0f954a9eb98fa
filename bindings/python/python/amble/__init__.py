"""Amble: smooth, temporally consistent trajectories for smart walkers and
guide robots (a Frenet-frame sampling planner with endpoint regulation and
momentum-aware optimisation, and the Frenetix baseline beside it).

- ``load_scenario(path)`` and ``simulate(scenario, method, device, config)``:
  a closed-loop run, the figures of ``cargo xtask simulate``;
- ``Planner``, ``World``, ``Plan``: one planning cycle for a device, the
  previous plan kept between calls;
- every error is an ``AmbleError`` (``ScenarioError``, ``DeviceError``,
  ``ConfigError``, ``WorldError``, ``PlanError``) carrying the Rust error's
  message: the file, the field and the line.
"""

from ._amble import (
    PLAN_COLUMNS,
    TRAJECTORY_COLUMNS,
    AmbleError,
    ConfigError,
    DeviceError,
    Plan,
    PlanError,
    Planner,
    Scenario,
    ScenarioError,
    World,
    WorldError,
    load_scenario,
    simulate,
)

__all__ = [
    "PLAN_COLUMNS",
    "TRAJECTORY_COLUMNS",
    "AmbleError",
    "ConfigError",
    "DeviceError",
    "Plan",
    "PlanError",
    "Planner",
    "Scenario",
    "ScenarioError",
    "World",
    "WorldError",
    "load_scenario",
    "simulate",
]
