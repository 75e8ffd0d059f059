"""The WheelRail FMUs driven by FMPy: validation, simulation, reset sweeps, repeated loading and
FMU states restored in a new process. The FMU paths come from run.sh (WHEELRAIL_FMU2/3)."""
import os
import pickle
import subprocess
import sys

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu, extract
from fmpy.fmi2 import FMU2Slave
from fmpy.validation import validate_fmu

FMUS = {2: os.environ.get("WHEELRAIL_FMU2"), 3: os.environ.get("WHEELRAIL_FMU3")}
OUTPUTS = ["min_effective_damping_ratio", "unstable_count", "contact_force_1", "growth_index"]


def fmu(version):
    path = FMUS[version]
    if not path or not os.path.exists(path):
        pytest.skip(f"FMI {version} FMU not built")
    return path


@pytest.mark.parametrize("version", [2, 3])
def test_validate_finds_no_problem(version):
    assert validate_fmu(fmu(version)) == []


@pytest.mark.parametrize("version", [2, 3])
def test_simulate(version):
    calls = []
    r = simulate_fmu(fmu(version), stop_time=0.05, output_interval=1e-3, start_values={"mu": 0.4},
                     output=OUTPUTS, debug_logging=True, fmi_call_logger=calls.append,
                     logger=lambda *a: None)
    assert len(r) >= 50
    assert np.all(np.isfinite(r["contact_force_1"]))
    assert r["unstable_count"][-1] > 0 and r["min_effective_damping_ratio"][-1] < 0
    assert r["growth_index"][-1] > 0
    assert any("DoStep" in c for c in calls)


@pytest.mark.parametrize("version", [2, 3])
def test_start_value_sweep_over_mu(version):
    counts = []
    for mu in [0.0, 0.1, 0.4, 0.8]:
        r = simulate_fmu(fmu(version), stop_time=0.005, output_interval=1e-3, start_values={"mu": mu},
                         output=["unstable_count"])
        counts.append(int(r["unstable_count"][-1]))
    assert counts[0] == 0 and counts[1] == 0 and counts[2] > 0 and counts[3] >= counts[2]


def rss_mb():
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024.0
    return 0.0


def test_reset_1000_times_without_memory_growth():
    path = fmu(2)
    md = read_model_description(path)
    unzipdir = extract(path)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    slave = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir, modelIdentifier=md.coSimulation.modelIdentifier,
                      instanceName="sweep")
    slave.instantiate()
    base = None
    for k in range(1000):
        slave.setupExperiment(startTime=0.0)
        slave.setReal([vr["mu"]], [0.1 + 0.6 * (k % 7) / 6])
        slave.enterInitializationMode()
        slave.exitInitializationMode()
        t = 0.0
        for _ in range(3):
            slave.doStep(currentCommunicationPoint=t, communicationStepSize=1e-3)
            t += 1e-3
        assert np.isfinite(slave.getReal([vr["contact_force_1"]])[0])
        slave.reset()
        if k == 50:
            base = rss_mb()
    assert rss_mb() - base < 20.0
    slave.freeInstance()


def test_simulate_500_times_in_one_process():
    path = fmu(2)
    base = None
    for k in range(500):
        r = simulate_fmu(path, stop_time=0.002, output_interval=1e-3, output=["unstable_count"])
        assert len(r) >= 2
        if k == 20:
            base = rss_mb()
    assert rss_mb() - base < 50.0


CONTINUE = r"""
import pickle, sys
import numpy as np
from fmpy import read_model_description, extract
from fmpy.fmi2 import FMU2Slave
path, blob = sys.argv[1], sys.argv[2]
state_bytes = open(blob, 'rb').read()
md = read_model_description(path)
vr = {v.name: v.valueReference for v in md.modelVariables}
s = FMU2Slave(guid=md.guid, unzipDirectory=extract(path), modelIdentifier='WheelRail', instanceName='b')
s.instantiate()
s.setupExperiment(startTime=0.0)
s.enterInitializationMode()
s.exitInitializationMode()
st = s.deSerializeFMUstate(state_bytes)
s.setFMUstate(st)
t = 0.01
out = []
for _ in range(10):
    s.doStep(currentCommunicationPoint=t, communicationStepSize=1e-3)
    t += 1e-3
    out.append(s.getReal([vr['contact_force_1']])[0])
print(repr(out))
"""


def test_serialized_state_continues_identically_in_a_new_process(tmp_path):
    path = fmu(2)
    md = read_model_description(path)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    s = FMU2Slave(guid=md.guid, unzipDirectory=extract(path), modelIdentifier="WheelRail", instanceName="a")
    s.instantiate()
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    s.setReal([vr["mu"]], [0.4])
    s.exitInitializationMode()
    t = 0.0
    for _ in range(10):
        s.doStep(currentCommunicationPoint=t, communicationStepSize=1e-3)
        t += 1e-3
    state = s.getFMUstate()
    blob = tmp_path / "state.bin"
    blob.write_bytes(bytes(s.serializeFMUstate(state)))
    s.freeFMUstate(state)
    expected = []
    for _ in range(10):
        s.doStep(currentCommunicationPoint=t, communicationStepSize=1e-3)
        t += 1e-3
        expected.append(s.getReal([vr["contact_force_1"]])[0])
    s.terminate()
    s.freeInstance()
    out = subprocess.run([sys.executable, "-c", CONTINUE, path, str(blob)], capture_output=True, text=True, check=True)
    assert eval(out.stdout.strip()) == expected
