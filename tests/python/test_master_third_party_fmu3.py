"""Our master (`terrafmu cosim`) on an FMI 3.0 FMU made by another exporter (pythonfmu3)."""
import os

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.validation import validate_fmu
from pythonfmu3.builder import FmuBuilder

from conftest import libpython, run_checked

HERE = os.path.dirname(os.path.abspath(__file__))
SIGNAL = np.array([(0.0, 1.0), (1.0, 3.0), (2.0, -1.0)], dtype=[("time", np.float64), ("u", np.float64)])


@pytest.fixture(scope="module")
def pythonfmu3_fmu(tmp_path_factory):
    out = tmp_path_factory.mktemp("pythonfmu3")
    path = FmuBuilder.build_FMU(os.path.join(HERE, "third_party", "gain_integrator3.py"), dest=out)
    assert validate_fmu(str(path)) == []
    return path


def run_master(terrafmu_bin, fmu, tmp_path, interpolation, params=()):
    inputs = tmp_path / "in.csv"
    inputs.write_text("time,u\n0,1\n1,3\n2,-1\n")
    out = tmp_path / f"out-{interpolation}.csv"
    # As for pythonfmu's FMI 2.0 binary: the host provides the interpreter's symbols.
    env = dict(os.environ, LD_PRELOAD=libpython())
    cmd = [terrafmu_bin, "cosim", "--fmu", fmu, "--input", inputs, "--output", out,
           "--step", "0.5", "--stop", "2", "--param", "gain=3", "--interpolation", interpolation]
    for p in params:
        cmd += ["--param", p]
    proc = run_checked(cmd, env=env)
    return np.genfromtxt(out, delimiter=",", names=True, dtype=None), proc.stdout


def test_master_runs_pythonfmu3_fmu_with_linear_inputs(terrafmu_bin, pythonfmu3_fmu, tmp_path):
    r, _ = run_master(terrafmu_bin, pythonfmu3_fmu, tmp_path, "linear")
    assert r.dtype.names == ("time", "y", "x", "steps", "ticks", "positive")
    # u at the step starts 0, 0.5, 1, 1.5 is 1, 2, 3, 1 (linear between rows).
    np.testing.assert_array_equal(r["time"], [0, 0.5, 1, 1.5, 2])
    np.testing.assert_array_equal(r["y"], [0, 3, 6, 9, 3])
    np.testing.assert_allclose(r["x"], [0, 0.5, 1.5, 3.0, 3.5], rtol=0, atol=1e-15)
    np.testing.assert_array_equal(r["steps"], [0, 1, 2, 3, 4])
    # Int64 beyond 32 bits, read with fmi3GetInt64 and written as integers.
    np.testing.assert_array_equal(r["ticks"], [0, 3_000_000_000, 6_000_000_000, 9_000_000_000, 12_000_000_000])
    np.testing.assert_array_equal(r["positive"], [0, 1, 1, 1, 1])


def test_master_runs_pythonfmu3_fmu_with_held_inputs(terrafmu_bin, pythonfmu3_fmu, tmp_path):
    r, _ = run_master(terrafmu_bin, pythonfmu3_fmu, tmp_path, "hold")
    # u held: 1, 1, 3, 3.
    np.testing.assert_array_equal(r["y"], [0, 3, 3, 9, 9])
    np.testing.assert_allclose(r["x"], [0, 0.5, 1.0, 2.5, 4.0], rtol=0, atol=1e-15)


def test_master_agrees_with_fmpy_on_pythonfmu3_fmu(terrafmu_bin, pythonfmu3_fmu, tmp_path):
    ours, _ = run_master(terrafmu_bin, pythonfmu3_fmu, tmp_path, "linear")
    theirs = simulate_fmu(
        str(pythonfmu3_fmu), fmi_type="CoSimulation", start_values={"gain": 3.0}, input=SIGNAL,
        output_interval=0.5, stop_time=2.0, output=["y", "x", "steps", "ticks"],
    )
    np.testing.assert_array_equal(theirs["time"], ours["time"])
    for name in ("y", "x", "steps", "ticks"):
        np.testing.assert_array_equal(theirs[name], ours[name], err_msg=name)


def test_the_fmu_ending_the_simulation_ends_the_run_where_fmpy_ends_it(terrafmu_bin, pythonfmu3_fmu, tmp_path):
    ours, stdout = run_master(terrafmu_bin, pythonfmu3_fmu, tmp_path, "linear", params=["end_time=1"])
    assert "the FMU ended the simulation at t = 1 (terminateSimulation)" in stdout
    theirs = simulate_fmu(
        str(pythonfmu3_fmu), fmi_type="CoSimulation", start_values={"gain": 3.0, "end_time": 1.0},
        input=SIGNAL, output_interval=0.5, stop_time=2.0, output=["y", "x", "steps", "ticks"],
    )
    np.testing.assert_array_equal(ours["time"], [0, 0.5, 1])
    np.testing.assert_array_equal(theirs["time"], ours["time"])
    for name in ("y", "x", "steps", "ticks"):
        np.testing.assert_array_equal(theirs[name], ours[name], err_msg=name)
