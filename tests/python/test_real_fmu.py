"""FMUs of the finite-element model (the short track of examples/short_track.toml, sliding across
the rail, where wheel-lateral modes near 630 Hz are unstable at μ = 0.8), built by run.sh with
`wheelrail reduce` and `wheelrail fmu`:

* fmpy validates both FMUs;
* the stability outputs equal the reduced model's own evaluation (`wheelrail sweep`) and agree
  with the full finite-element analysis (`wheelrail analyze`) to the reduced model's accuracy;
* in the unstable case the envelope of the simulated contact force grows at max Re λ (within
  2 %), and with the wheels rolling (no friction coupling) it decays."""

import csv
import json
import os

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.validation import validate_fmu

FMUS = {2: os.environ.get("WHEELRAIL_REAL_FMU2"), 3: os.environ.get("WHEELRAIL_REAL_FMU3")}
SWEEP = os.environ.get("WHEELRAIL_REAL_SWEEP")
ANALYSIS = os.environ.get("WHEELRAIL_REAL_ANALYSIS")
OUTPUTS = ["min_effective_damping_ratio", "max_growth_rate", "unstable_count",
           "dominant_frequency_hz", "contact_force_1"]


def fmu(version):
    path = FMUS[version]
    if not path or not os.path.exists(path):
        pytest.skip("real-model FMUs are built by tests/python/run.sh")
    return path


def sweep_row(mu):
    with open(SWEEP) as f:
        for row in csv.DictReader(f):
            if abs(float(row["mu"]) - mu) < 1e-12:
                return row
    raise KeyError(mu)


@pytest.mark.parametrize("version", [2, 3])
def test_validates(version):
    assert validate_fmu(fmu(version)) == []


@pytest.mark.parametrize("version", [2, 3])
def test_stability_outputs_match_the_reduced_and_the_full_model(version):
    path = fmu(version)
    for mu in (0.4, 0.8):
        r = simulate_fmu(path, stop_time=1e-3, output_interval=1e-3, start_values={"mu": mu},
                         output=OUTPUTS)
        row = sweep_row(mu)
        assert r["min_effective_damping_ratio"][-1] == pytest.approx(
            float(row["min_effective_damping_ratio"]), rel=1e-6, abs=1e-9)
        assert r["unstable_count"][-1] == int(row["unstable_count"])
    with open(ANALYSIS) as f:
        full = json.load(f)
    assert full["parameters"]["mu"] == 0.8
    r = simulate_fmu(path, stop_time=1e-3, output_interval=1e-3, start_values={"mu": 0.8},
                     output=OUTPUTS)
    unstable = [m for m in full["modes"] if m["unstable"]]
    assert len(unstable) > 0 and r["unstable_count"][-1] == len(unstable)
    worst = max(unstable, key=lambda m: m["real"])
    assert r["max_growth_rate"][-1] == pytest.approx(worst["real"], rel=0.05)
    assert r["dominant_frequency_hz"][-1] == pytest.approx(worst["frequency_hz"], rel=5e-3)
    zeta_full = full["min_effective_damping_ratio"]
    assert abs(r["min_effective_damping_ratio"][-1] - zeta_full) <= max(5e-4, 0.05 * abs(zeta_full))


def envelope(t, y, window):
    """Peak |y| per window of `window` seconds: (window centres, peaks)."""
    edges = np.arange(t[0], t[-1], window)
    centres, peaks = [], []
    for a in edges:
        inside = (t >= a) & (t < a + window)
        if inside.sum() > 2:
            centres.append(a + window / 2)
            peaks.append(np.abs(y[inside]).max())
    return np.array(centres), np.array(peaks)


@pytest.mark.parametrize("version", [2, 3])
def test_contact_force_envelope_grows_at_the_growth_rate(version):
    r = simulate_fmu(fmu(version), stop_time=2.0, output_interval=1e-4, start_values={"mu": 0.8},
                     output=OUTPUTS)
    rate = r["max_growth_rate"][-1]
    assert rate > 0
    t, peaks = envelope(r["time"], r["contact_force_1"], 0.01)
    late = t > 1.0  # the faster of the unstable modes dominates after ≈ 1 s
    slope = np.polyfit(t[late], np.log(peaks[late]), 1)[0]
    assert slope == pytest.approx(rate, rel=0.02)


@pytest.mark.parametrize("version", [2, 3])
def test_contact_force_decays_when_the_wheels_roll(version):
    r = simulate_fmu(fmu(version), stop_time=0.5, output_interval=1e-4,
                     start_values={"mu": 0.8, "sliding": False}, output=OUTPUTS)
    assert r["unstable_count"][-1] == 0
    t, peaks = envelope(r["time"], r["contact_force_1"], 0.01)
    assert np.all(np.isfinite(peaks))
    assert peaks[-5:].max() < 0.1 * peaks[:5].max()
