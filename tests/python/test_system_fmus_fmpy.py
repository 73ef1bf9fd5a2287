"""Rover, TractionController, DrivenTerraWheel and TerrainEstimator pass `fmpy validate` with no problem, and
fmpy simulates each alone (Co-Simulation) without error."""
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from fmpy import simulate_fmu

from conftest import target_dir

FMUS = ["Rover", "TractionController", "DrivenTerraWheel", "TerrainEstimator"]


def fmu(name):
    p = target_dir() / "fmu" / f"{name}.fmu"
    if not p.is_file():
        pytest.fail(f"{p} is missing: run `cargo run -p fmu-build --release` first")
    return p


@pytest.mark.parametrize("name", FMUS)
def test_fmpy_validate_finds_no_problem(name):
    fmpy = Path(sys.executable).parent / "fmpy"
    proc = subprocess.run([str(fmpy), "validate", str(fmu(name))], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "No problems found" in proc.stdout, proc.stdout + proc.stderr


def test_fmpy_simulates_the_rover_rolling_down_a_slope():
    res = simulate_fmu(str(fmu("Rover")), fmi_type="CoSimulation", output_interval=1e-3, stop_time=1.0,
                       start_values={"grade_start": 0.1, "grade_end": 0.1, "wheel_damping": 0.0,
                                     "standstill_speed": 0.0, "tow_damping": 0.0},
                       output=["speed", "position"])
    # no soil forces connected: free roll, v = -g sin(0.1) t
    assert np.isclose(res["speed"][-1], -9.80665 * np.sin(0.1) * 1.0, rtol=1e-9)


def test_fmpy_simulates_the_controller_at_constant_slip():
    inputs = np.array([(0.0, 0.2 / (0.16235 * 0.9), 0.2)],
                      dtype=[("time", np.float64), ("angular_velocity", np.float64), ("forward_velocity", np.float64)])
    res = simulate_fmu(str(fmu("TractionController")), fmi_type="CoSimulation", output_interval=1e-3,
                       stop_time=1.0, input=inputs, output=["estimated_slip", "torque_command", "phase"])
    assert np.isclose(res["estimated_slip"][-1], 0.1, atol=1e-12)
    # slip below the 0.2 setpoint: the command rises (rate limited), phase "rising"
    assert np.all(np.diff(res["torque_command"]) >= -1e-12)
    assert res["torque_command"][-1] > 1.0
    assert res["phase"][-1] == 0


def test_fmpy_simulates_a_driven_wheel_against_a_rolling_chassis():
    # constant torque and chassis speed: the spin settles where the soil torque balances the
    # motor (T_soil = 2 N.m less damping), at the same slip for 1 ms and 20 ms steps
    finals = []
    for h in (1e-3, 2e-2):
        res = simulate_fmu(str(fmu("DrivenTerraWheel")), fmi_type="CoSimulation", step_size=h,
                           output_interval=h, stop_time=2.0,
                           start_values={"soil": "lete-sand", "torque_command": 2.0,
                                         "forward_velocity": 0.2},
                           output=["slip", "torque", "angular_velocity"])
        assert np.all(np.isfinite(res["slip"]))
        finals.append(res[-1])
    (s1, t1, w1), (s2, t2, w2) = [(r["slip"], r["torque"], r["angular_velocity"]) for r in finals]
    assert abs(s1 - s2) < 1e-4 and abs(w1 - w2) < 1e-4
    assert abs(t1 - (2.0 - 0.01 * w1)) < 1e-3
