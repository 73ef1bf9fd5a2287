"""TerrainEstimator in fmpy and in a closed loop under three masters.

fmpy: `fmpy validate` finds no problem (FMI 2.0 and 3.0), and fmpy simulates the estimator
alone on a constant-slip input signal. The loop: a DrivenTerraWheel on dry sand held at
0.1 m/s, a TerrainEstimator that starts from lete-sand and reads the wheel's encoder, motor
torque, pull and sinkage, and a TractionController with `use_measured_slip` and
`use_setpoint_inputs` that regulates the estimator's slip estimate to the estimator's
setpoint (its seven setpoint_* outputs wired one-to-one to the setpoint_*_input inputs).
Written as an SSP system here, run by our Rust master (`terrafmu system run`), libcosimpy and
ecospy. They must agree within the system tolerance of test_system_masters.py until the
estimator first adopts a new setpoint: adoption is a threshold decision on the
identification's spread, which the wheels' round-off can move by a step, and at one slip
and one load the identification is poorly conditioned, so after it the masters' soil
estimates part; their held setpoints must end equal. The setpoint must move from the
lete-sand optimum to near the dry-sand one, with the controller holding the estimated slip
at it.
"""
import shutil
import subprocess
import sys
from pathlib import Path
from xml.sax.saxutils import quoteattr

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.validation import validate_fmu

from conftest import run_checked, target_dir
from test_system_masters import AGREEMENT_ABS, AGREEMENT_REL, run_ecos, run_libcosim

SETPOINT = ["slip", "load", "torque", "drawbar_pull", "tractive_efficiency",
            "dynamic_traction_ratio", "torque_slip_gradient"]
STEP = 0.005
DURATION = 30.0
RECORD_EVERY = 100


# The loop's instruments: a visual ground speed quantised to 1 mm/s (a constant speed then
# repeats its value legitimately; an unquantised noisy channel that repeats is taken for
# stuck), the pull, and the sinkage to 0.1 mm, with which the pressure-sinkage pair is
# identified well enough for the setpoint to adapt (docs/online.md §8).
SENSORS = """seed = 5
[encoder]
counts_per_revolution = 65536
rate = 50.0
[motor_current]
torque_constant = 0.1
current = { rate = 100.0, noise = 0.2, resolution = 0.01 }
[imu]
acceleration = { rate = 100.0, noise = 0.02 }
pitch = { rate = 100.0, noise = 0.0035 }
[ground_speed]
kind = "visual"
rate = 10.0
noise = 0.0004
resolution = 0.001
[sinkage]
rate = 100.0
noise = 0.0001
[drawbar_pull]
rate = 100.0
noise = 0.2
"""


def sensors_file(directory: Path) -> str:
    path = directory / "sensors.toml"
    path.write_text(SENSORS)
    return str(path)


def fmu(name, version=2):
    p = target_dir() / ("fmu" if version == 2 else "fmu3") / f"{name}.fmu"
    if not p.is_file():
        pytest.fail(f"{p} is missing: run `cargo run -p fmu-build --release` first")
    return p


@pytest.mark.parametrize("version", [2, 3])
def test_fmpy_validate_finds_no_problem(version):
    if version == 2:
        fmpy = Path(sys.executable).parent / "fmpy"
        proc = subprocess.run([str(fmpy), "validate", str(fmu("TerrainEstimator"))],
                              capture_output=True, text=True)
        assert proc.returncode == 0 and "No problems found" in proc.stdout, proc.stdout + proc.stderr
    else:
        assert validate_fmu(str(fmu("TerrainEstimator", 3))) == []


def test_fmpy_simulates_the_estimator_at_constant_slip(tmp_path):
    rs = 0.15735 + 0.5 * 0.01
    signal = np.array([(0.0, 0.1 / (rs * 0.8), 0.1, 1.2, 6.0, 0.004, 36.75)],
                      dtype=[("time", np.float64), ("angular_velocity", np.float64),
                             ("ground_speed", np.float64), ("measured_torque", np.float64),
                             ("drawbar_pull", np.float64), ("sinkage", np.float64),
                             ("normal_load", np.float64)])
    names = ["estimated_slip", "estimated_slip_std", "estimated_speed", "setpoint_slip",
             "estimated_cohesion", "soil_changes_detected"]
    res = simulate_fmu(str(fmu("TerrainEstimator")), fmi_type="CoSimulation", step_size=1e-3,
                       output_interval=1e-3, stop_time=3.0, input=signal, output=names,
                       start_values={"sensors_file": sensors_file(tmp_path)})
    for n in names:
        assert np.all(np.isfinite(res[n])), n
    assert abs(res["estimated_slip"][-1] - 0.2) < 1e-3
    assert abs(res["estimated_speed"][-1] - 0.1) < 1e-3
    assert np.all(res["estimated_slip_std"] > 0)
    # the estimate moved away from the prior's cohesion (lete-sand, 1300 Pa)
    assert res["estimated_cohesion"][-1] != 1300.0


def connections():
    c = [("ctrl", "torque_command", "wheel", "torque_command")]
    for out, to in [("angular_velocity", "angular_velocity"), ("motor_torque", "measured_torque"),
                    ("drawbar_pull", "drawbar_pull"), ("sinkage", "sinkage")]:
        c.append(("wheel", out, "est", to))
    for out in ["angular_velocity", "drawbar_pull"]:
        c.append(("wheel", out, "ctrl", out))
    c.append(("wheel", "motor_torque", "ctrl", "measured_torque"))
    c.append(("est", "estimated_slip", "ctrl", "measured_slip"))
    c += [("est", f"setpoint_{f}", "ctrl", f"setpoint_{f}_input") for f in SETPOINT]
    return c


def components(sensors: str):
    """name -> (model, [(parameter, type, value)])"""
    load = ("normal_load", "Real", 36.75)
    return {
        "wheel": ("DrivenTerraWheel", [("soil", "String", "dry-sand"), ("forward_velocity", "Real", 0.1), load]),
        "est": ("TerrainEstimator", [("soil", "String", "lete-sand"), ("ground_speed", "Real", 0.1), load,
                                     ("sensors_file", "String", sensors)]),
        "ctrl": ("TractionController", [("use_setpoint_inputs", "Boolean", "true"),
                                        ("use_measured_slip", "Boolean", "true"),
                                        ("forward_velocity", "Real", 0.1), load]),
    }


def write_ssp(out: Path) -> Path:
    (out / "resources").mkdir(parents=True)
    comps = components(sensors_file(out.parent))
    cons = connections()
    elements = []
    for name, (model, params) in comps.items():
        shutil.copy(fmu(model), out / "resources" / f"{model}.fmu")
        conns = [(c[1], "output") for c in cons if c[0] == name] + [(c[3], "input") for c in cons if c[2] == name]
        seen, connectors = set(), []
        for n, kind in conns:
            if n not in seen:
                seen.add(n)
                connectors.append(f'<ssd:Connector name={quoteattr(n)} kind="{kind}"><ssc:Real/></ssd:Connector>')
        values = "".join(f'<ssv:Parameter name={quoteattr(p)}><ssv:{t} value={quoteattr(str(v))}/></ssv:Parameter>'
                         for p, t, v in params)
        elements.append(
            f'<ssd:Component name="{name}" source="resources/{model}.fmu" type="application/x-fmu-sharedlibrary">'
            f'<ssd:Connectors>{"".join(connectors)}</ssd:Connectors>'
            '<ssd:ParameterBindings><ssd:ParameterBinding><ssd:ParameterValues>'
            f'<ssv:ParameterSet version="1.0" name="initial_values"><ssv:Parameters>{values}</ssv:Parameters>'
            '</ssv:ParameterSet></ssd:ParameterValues></ssd:ParameterBinding></ssd:ParameterBindings></ssd:Component>')
    links = "".join(f'<ssd:Connection startElement="{a}" startConnector="{b}" endElement="{c}" endConnector="{d}"/>'
                    for a, b, c, d in cons)
    ssd = ('<?xml version="1.0" encoding="UTF-8"?>\n'
           '<ssd:SystemStructureDescription version="1.0" name="estimator_loop" '
           'xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription" '
           'xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon" '
           'xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" '
           'xmlns:osp="http://opensimulationplatform.com/SSP/OSPAnnotations">'
           f'<ssd:System name="estimator_loop"><ssd:Elements>{"".join(elements)}</ssd:Elements>'
           f'<ssd:Connections>{links}</ssd:Connections></ssd:System>'
           f'<ssd:DefaultExperiment startTime="0" stopTime="{DURATION}"><ssd:Annotations>'
           '<ssc:Annotation type="com.opensimulationplatform"><osp:Algorithm>'
           f'<osp:FixedStepAlgorithm baseStepSize="{STEP}"/></osp:Algorithm></ssc:Annotation>'
           '</ssd:Annotations></ssd:DefaultExperiment></ssd:SystemStructureDescription>\n')
    (out / "SystemStructure.ssd").write_text(ssd)
    return out


COLUMNS = ["wheel.slip", "wheel.angular_velocity", "wheel.motor_torque", "est.estimated_slip",
           "est.estimated_cohesion", "est.estimated_friction_angle", "est.setpoint_slip",
           "est.setpoint_torque", "ctrl.torque_command", "ctrl.slip_error"]


@pytest.fixture(scope="module")
def loop(terrafmu_bin, tmp_path_factory):
    ssp = write_ssp(tmp_path_factory.mktemp("loop") / "system")
    csv = ssp.parent / "ours.csv"
    run_checked([terrafmu_bin, "system", "run", ssp, "--out", csv, "--record-every", RECORD_EVERY])
    return ssp, np.genfromtxt(csv, delimiter=",", names=True, deletechars="")


# the max-TE optimum slips of the two soils at 36.75 N (docs/online.md §4)
PRIOR_OPTIMUM, DRY_SAND_OPTIMUM = 0.1000, 0.1487


def test_the_controller_holds_the_estimated_slip_at_the_adapted_setpoint(loop):
    _, ours = loop
    late = ours["time"] >= DURATION - 20.0
    s = ours["est.setpoint_slip"]
    assert abs(s[0] - PRIOR_OPTIMUM) < 1e-3 and abs(s[-1] - DRY_SAND_OPTIMUM) < 0.01, s
    # within the observer's probing around the setpoint, which resumes whenever the optimum's
    # spread grows (the sweep is at zero at the recorded instants)
    assert np.all(np.abs(ours["ctrl.slip_error"][late]) < 0.01)
    assert np.all(np.abs(ours["est.estimated_slip"][late] - ours["wheel.slip"][late]) < 0.01)
    assert np.all(np.abs(ours["wheel.slip"][late] - s[late]) < 0.01)


@pytest.mark.parametrize("master", ["libcosim", "ecos"])
def test_rust_master_and_third_party_master_agree_on_the_loop(loop, master):
    ssp, ours = loop
    steps = int(round(DURATION / STEP))
    if master == "libcosim":
        theirs = run_libcosim(ssp / "SystemStructure.ssd", COLUMNS, STEP, steps)
    else:
        theirs = run_ecos(ssp, COLUMNS, STEP, steps)
    assert theirs.shape[0] == len(ours) - 1
    s = ours["est.setpoint_slip"]
    adopted = ours["time"][int(np.argmax(s != s[0]))]
    assert adopted > 0, "the setpoint never changed"
    early = ours["time"][1:] < adopted
    j = COLUMNS.index("est.setpoint_slip")
    assert abs(theirs[-1, j] - s[-1]) < 1e-3, (theirs[-1, j], s[-1])
    for j, c in enumerate(COLUMNS):
        a, b = ours[c][1:][early], theirs[:, j][early]
        assert np.all(np.isfinite(a)) and np.all(np.isfinite(b)), c
        excess = np.abs(a - b) - (AGREEMENT_ABS + AGREEMENT_REL * np.abs(a))
        k = int(np.argmax(excess))
        assert excess[k] <= 0, f"{c} differs at t = {ours['time'][k + 1]}: ours {a[k]!r}, {master} {b[k]!r}"
