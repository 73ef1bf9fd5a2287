"""Every FMI 3.0 FMU in fmpy: validation with no problems, simulate_fmu through fmpy's FMI 3
Co-Simulation path, and outputs equal, bit for bit, to the FMI 2.0 FMU of the same model
on the same inputs (the same library serves both archives)."""
import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

from conftest import target_dir
from wheel_cases import H, N, structured_input

MODELS = ["TerraWheel", "DrivenTerraWheel", "TractionController", "TerrainEstimator", "Rover", "Trivial"]


def fmus(model):
    paths = target_dir() / "fmu" / f"{model}.fmu", target_dir() / "fmu3" / f"{model}.fmu"
    for p in paths:
        if not p.is_file():
            pytest.fail(f"{p} is missing: run `cargo run -p fmu-build --release` first")
    return paths


@pytest.mark.parametrize("model", MODELS)
def test_fmi3_fmu_validates_with_no_problems(model):
    _, fmu3 = fmus(model)
    problems = validate_fmu(str(fmu3))
    assert problems == [], "\n".join(problems)
    md = read_model_description(str(fmu3))
    assert md.fmiVersion == "3.0" and md.coSimulation is not None


def outputs(md):
    return [v.name for v in md.modelVariables if v.causality == "output"]


@pytest.mark.parametrize("model", MODELS)
def test_fmi3_outputs_equal_fmi2_outputs_bitwise(model):
    fmu2, fmu3 = fmus(model)
    md2 = read_model_description(str(fmu2))
    names = outputs(md2)
    # TerraWheel gets the structured input signal of the FMI 2 tests; the others run on
    # their start values over their default experiment's step.
    kwargs = dict(fmi_type="CoSimulation", output=names, validate=True)
    if model == "TerraWheel":
        kwargs.update(output_interval=H, stop_time=N * H, input=structured_input())
    else:
        step = float(md2.defaultExperiment.stepSize or 1e-3)
        kwargs.update(output_interval=step, stop_time=200 * step)
    r2 = simulate_fmu(str(fmu2), **kwargs)
    r3 = simulate_fmu(str(fmu3), **kwargs)
    assert len(r2) == len(r3) > 10
    for name in ["time"] + names:
        a, b = np.asarray(r2[name]), np.asarray(r3[name])
        if a.dtype.kind == "f":
            assert np.array_equal(a.view(np.uint64), b.view(np.uint64)), f"{model}.{name}"
        else:
            assert np.array_equal(a, b), f"{model}.{name}"
    varying = [n for n in names if np.asarray(r3[n]).dtype.kind == "f" and np.ptp(r3[n]) > 0]
    if model == "TerraWheel":
        assert "drawbar_pull" in varying
