"""Every FMI 3.0 FMU in fmi-sim (rust-fmi's simulator, when installed): it loads the model
description (a Float64's unit comes from its Float64Type, the only form its schema reads),
runs the co-simulation, and gives our master's outputs on the same FMU and inputs."""
import csv
import os
import shutil
from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description

from conftest import run_checked, target_dir
from wheel_cases import ATOL, H, N, RTOL, write_input_csv

MODELS = ["TerraWheel", "DrivenTerraWheel", "TractionController", "TerrainEstimator", "Rover", "Trivial"]


def fmi_sim_binary():
    found = os.environ.get("FMI_SIM") or shutil.which("fmi-sim")
    return Path(found) if found else None


def read_rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def number(cell):
    """fmi-sim writes Booleans as true/false; our master as 1/0."""
    return {"true": 1.0, "false": 0.0}[cell] if cell in ("true", "false") else float(cell)


@pytest.mark.skipif(fmi_sim_binary() is None and os.environ.get("REQUIRE_FMI_SIM") != "1",
                    reason="fmi-sim not installed (cargo install fmi-sim; set REQUIRE_FMI_SIM=1 to make this a failure)")
@pytest.mark.parametrize("model", MODELS)
def test_fmi_sim_runs_the_fmi3_fmu_and_gives_our_masters_outputs(model, terrafmu_bin, tmp_path):
    binary = fmi_sim_binary()
    assert binary is not None, "REQUIRE_FMI_SIM=1 but fmi-sim is not on PATH"
    fmu = target_dir() / "fmu3" / f"{model}.fmu"
    if not fmu.is_file():
        pytest.fail(f"{fmu} is missing: run `cargo run -p fmu-build --release` first")
    # TerraWheel gets the wheel trajectory; the others run on their start values over 200
    # steps of their default experiment's step.
    if model == "TerraWheel":
        step, steps, inputs = H, N, ["--input-file", write_input_csv(tmp_path / "in.csv")]
    else:
        step = float(read_model_description(str(fmu)).defaultExperiment.stepSize or 1e-3)
        steps, inputs = 200, []
    theirs = tmp_path / "fmi-sim.csv"
    proc = run_checked([binary, "--model", fmu, *inputs, "--output-file", theirs,
                        "co-simulation", "--output-interval", repr(step), "-f", repr(steps * step)])
    assert "error" not in (proc.stdout + proc.stderr).lower(), proc.stdout + proc.stderr
    ours = tmp_path / "ours.csv"
    master_inputs = ["--input", inputs[1]] if inputs else []
    run_checked([terrafmu_bin, "cosim", "--fmu", fmu, *master_inputs, "--output", ours,
                 "--step", repr(step), "--stop", repr(steps * step)])
    a, b = read_rows(theirs), read_rows(ours)
    assert len(a) == len(b) == steps + 1, (len(a), len(b))
    names = list(b[0].keys())
    assert set(names) <= set(a[0].keys()), f"fmi-sim columns {list(a[0])} lack some of {names}"
    for name in names:
        x = np.array([number(r[name]) for r in a])
        y = np.array([number(r[name]) for r in b])
        np.testing.assert_allclose(x, y, rtol=RTOL, atol=ATOL, err_msg=f"{model}: fmi-sim vs our master: {name}")
