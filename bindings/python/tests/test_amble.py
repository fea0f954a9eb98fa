"""The Python bindings against the Rust tools they wrap.

- ``amble.simulate`` gives the figures of ``cargo xtask simulate`` (timing
  aside) on a bundled walkway, and the same trajectory;
- a 100-cycle ``Planner.plan`` loop along a polyline with a pedestrian
  reaches the end with no NaN;
- every file of ``tests/malformed/`` raises an exception naming it;
- bad values of ``World`` and ``Planner.plan`` are exceptions naming them.

``cargo xtask simulate`` is run from the repository (``AMBLE_ROOT``, default
three folders up); set ``AMBLE_XTASK_RESULTS`` to a folder it already wrote
to skip that run.
"""

import csv
import json
import math
import os
import pathlib
import subprocess
import sys

import numpy as np
import pytest

import amble

ROOT = pathlib.Path(os.environ.get("AMBLE_ROOT", pathlib.Path(__file__).resolve().parents[3]))
WALKWAY = ROOT / "scenarios" / "walkway" / "corridor_pedestrians.toml"
MALFORMED = ROOT / "tests" / "malformed"
# wall-clock figures: the only keys of metrics.json that differ run to run
TIMING = {"cycle_ms_median", "cycle_ms_p95", "candidates_per_s"}


def without_timing(metrics):
    out = dict(metrics)
    out["timing"] = {k: v for k, v in metrics["timing"].items() if k not in TIMING}
    return out


@pytest.fixture(scope="module")
def xtask_run(tmp_path_factory):
    given = os.environ.get("AMBLE_XTASK_RESULTS")
    if given:
        return pathlib.Path(given)
    out = tmp_path_factory.mktemp("xtask")
    subprocess.run(
        ["cargo", "xtask", "simulate", "--scenario", str(WALKWAY), "--method", "proposed", "--out", str(out)],
        cwd=ROOT,
        check=True,
    )
    return out


def test_simulate_gives_the_figures_of_cargo_xtask_simulate(xtask_run):
    scenario = amble.load_scenario(WALKWAY)
    assert scenario.format == "walkway" and scenario.name == "corridor_pedestrians"
    metrics, trajectory = amble.simulate(scenario, method="proposed")
    expected = json.loads((xtask_run / "metrics.json").read_text())
    assert set(metrics) == set(expected)
    assert without_timing(metrics) == without_timing(expected)
    assert metrics["outcome"]["goal_reached"] is True

    with open(xtask_run / "trajectory.csv", newline="") as f:
        rows = list(csv.reader(f))
    assert tuple(rows[0]) == amble.TRAJECTORY_COLUMNS
    written = np.array(rows[1:], dtype=float)
    assert trajectory.shape == written.shape
    assert trajectory.dtype == np.float64
    # the file rounds t to 3 decimals and the rest to 6
    tol = np.full(trajectory.shape[1], 5e-7)
    tol[1] = 5e-4
    assert np.all(np.abs(trajectory - written) <= tol)


def test_simulate_takes_a_device_and_a_config(tmp_path):
    scenario = amble.load_scenario(WALKWAY)
    config = tmp_path / "amble.toml"
    config.write_text("threads = 1\n")
    metrics, trajectory = amble.simulate(
        scenario, "baseline", device=str(ROOT / "devices" / "walker.toml"), config=config, max_steps=20
    )
    assert metrics["method"] == "baseline"
    assert len(trajectory) <= 21
    with pytest.raises(ValueError, match="unknown method `fastest`"):
        amble.simulate(scenario, "fastest")


PATH = [[0.0, 0.0], [4.0, 0.0], [8.0, 1.5]]
END = PATH[-1]


def walkway_world(t):
    """An 8.3 m walkway with a bend, a bollard, and a pedestrian crossing
    it from the right at 0.4 m/s (at x = 5 m)."""
    return amble.World(
        path=PATH,
        left=1.3,
        right=1.3,
        obstacles=[
            {"circle": 0.15, "position": [2.0, 0.5], "label": "bollard"},
            {
                "circle": 0.3,
                "position": [5.0, -3.2 + 0.4 * t],
                "velocity": [0.0, 0.4],
                "covariance": [[0.0025, 0.0], [0.0, 0.0025]],
            },
        ],
        t=t,
    )


def test_a_hundred_cycles_along_a_polyline_reach_the_end_with_no_nan():
    planner = amble.Planner(method="proposed", device="walker")
    assert planner.method == "proposed"
    state = dict(t=0.0, x=0.3, y=-0.1, heading=0.0, speed=1.0, accel=0.0)
    modes = []
    closest = math.inf
    for _ in range(100):
        plan = planner.plan(walkway_world(state["t"]), **state)
        assert plan.status in ("ok", "emergency")
        traj = plan.trajectory
        assert traj.shape[1] == len(amble.PLAN_COLUMNS) == 7
        assert np.all(np.isfinite(traj))
        modes.append(plan.mode)
        # the walker executes the plan for one 0.1 s cycle
        t1 = state["t"] + 0.1
        row = [np.interp(t1, traj[:, 0], traj[:, k]) for k in range(7)]
        state = dict(t=t1, x=row[1], y=row[2], heading=row[3], speed=row[4], accel=row[5])
        closest = min(closest, math.hypot(state["x"] - 5.0, state["y"] - (-3.2 + 0.4 * t1)))
    assert modes[0] == "reinitialised" and modes[1:].count("continued") == 99
    to_end = math.hypot(END[0] - state["x"], END[1] - state["y"])
    assert to_end < 1.0, f"{to_end:.2f} m from the end"
    assert state["speed"] < 0.2, "stopping before the end"
    # centres farther apart than the pedestrian's radius and the walker's half width
    assert closest > 0.6, f"{closest:.2f} m from the pedestrian"


def test_reset_forgets_the_previous_plan():
    planner = amble.Planner()
    world = walkway_world(0.0)
    first = planner.plan(world, t=0.0, x=0.3, y=0.0, heading=0.0, speed=0.5)
    assert first.mode == "reinitialised" and first.reason == "no previous plan"
    q = first.trajectory[1]
    second = planner.plan(world, t=q[0], x=q[1], y=q[2], heading=q[3], speed=q[4], accel=q[5])
    assert second.mode == "continued" and second.reason is None
    planner.reset()
    third = planner.plan(world, t=q[0], x=q[1], y=q[2], heading=q[3], speed=q[4], accel=q[5])
    assert third.mode == "reinitialised"


def malformed_cases():
    if sys.version_info >= (3, 11):
        import tomllib
    else:  # pragma: no cover - CI runs 3.11
        tomllib = pytest.importorskip("tomli")
    with open(MALFORMED / "manifest.toml", "rb") as f:
        return tomllib.load(f)["case"]


@pytest.mark.parametrize("case", malformed_cases(), ids=lambda c: c["file"])
def test_every_malformed_file_raises_an_exception_naming_it(case):
    faulty = str(MALFORMED / case["file"])
    entry = str(MALFORMED / case.get("via", case["file"]))
    if case.get("kind", "scenario") == "device":
        with pytest.raises(amble.DeviceError) as err:
            amble.Planner(device=entry)
        with pytest.raises(amble.DeviceError):
            amble.simulate(amble.load_scenario(WALKWAY), device=entry)
    else:
        with pytest.raises(amble.AmbleError) as err:
            amble.simulate(amble.load_scenario(entry), max_steps=1)
    message = str(err.value)
    where = f"{faulty}:{case['line']}:" if "line" in case else faulty
    assert where in message
    assert case["names"] in message
    assert "\n" not in message


def test_a_bad_config_names_the_file_and_field(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[interaction]\nsigma_r = 0.0\n")
    with pytest.raises(amble.ConfigError, match=r"bad\.toml.*interaction\.sigma_r"):
        amble.Planner(config=bad)


def test_bad_world_values_are_named():
    path = [[0.0, 0.0], [5.0, 0.0], [10.0, 1.0]]
    with pytest.raises(amble.WorldError, match=r"path\[1\]\.y"):
        amble.World(path=[[0.0, 0.0], [5.0, float("nan")], [10.0, 1.0]], left=1.0, right=1.0)
    with pytest.raises(amble.WorldError, match=r"obstacles\[1\]\.radius"):
        amble.World(path, 1.0, 1.0, [{"circle": 0.2, "position": [2, 0.5]}, {"circle": -1.0, "position": [3, 0]}])
    with pytest.raises(amble.WorldError, match=r"obstacles\[1\]"):
        amble.World(path, 1.0, 1.0, [{"polygon": [[1, 1], [2, 1], [2, 2]]}, {"circle": 0.3, "position": [4, 0], "velocity": [float("inf"), 0]}])
    with pytest.raises(amble.WorldError, match=r"unknown key `colour`"):
        amble.World(path, 1.0, 1.0, [{"circle": 0.2, "position": [2, 0.5], "colour": "red"}])
    with pytest.raises(amble.WorldError, match=r"needs exactly one of `circle`"):
        amble.World(path, 1.0, 1.0, [{"position": [2, 0.5]}])
    with pytest.raises(amble.WorldError, match=r"one per path point"):
        amble.World(path, [1.0, 1.0], [1.0, 1.0, 1.0])
    # per-point widths and a predicted agent are accepted
    world = amble.World(path, [1.0, 1.2, 1.0], 1.0, [{"circle": 0.3, "trajectory": [[0, 8, -2], [5, 8, 2]]}])
    assert world.obstacles == 1 and world.length > 10.0


def test_a_nan_state_is_a_plan_error_naming_the_field():
    planner = amble.Planner()
    world = walkway_world(0.0)
    for field in ("x", "speed", "heading"):
        state = dict(t=0.0, x=0.3, y=0.0, heading=0.0, speed=0.5)
        state[field] = float("nan")
        with pytest.raises(amble.PlanError, match=f"`{field}`"):
            planner.plan(world, **state)
    # and it plans again afterwards
    assert planner.plan(world, t=0.0, x=0.3, y=0.0, heading=0.0, speed=0.5).status == "ok"
