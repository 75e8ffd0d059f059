"""FMUs of the finite-element model: fmpy validates and simulates both, and the stability outputs
equal the reduced model's own evaluation (`wheelrail sweep`) at the same parameters.

Not part of tests/python/run.sh yet: with the 314-coordinate reduced model of the short track the
FMU's first step (state-space exponential and spectrum of a 628 × 628 matrix in the FMU's
single-threaded dense kernels) takes minutes. Run it by hand with WHEELRAIL_REAL_FMU2/3 (from
`wheelrail fmu --reduced ...`) and WHEELRAIL_REAL_SWEEP (a `wheelrail sweep --param mu --from 0.4
--to 0.8 --steps 2 --csv` of the same reduced model)."""

import csv
import os

import pytest
from fmpy import simulate_fmu
from fmpy.validation import validate_fmu

FMUS = {2: os.environ.get("WHEELRAIL_REAL_FMU2"), 3: os.environ.get("WHEELRAIL_REAL_FMU3")}
SWEEP = os.environ.get("WHEELRAIL_REAL_SWEEP")


def reference(mu):
    with open(SWEEP) as f:
        for row in csv.DictReader(f):
            if abs(float(row["mu"]) - mu) < 1e-12:
                return float(row["min_effective_damping_ratio"]), int(row["unstable_count"])
    raise KeyError(mu)


@pytest.mark.parametrize("version", [2, 3])
def test_real_fmu_matches_the_reduced_model(version):
    path = FMUS[version]
    if not path:
        pytest.skip("real-model FMUs are built by tests/python/run.sh")
    assert validate_fmu(path) == []
    for mu in (0.4, 0.8):
        result = simulate_fmu(path, stop_time=0.01, output_interval=0.001, start_values={"mu": mu},
                              output=["min_effective_damping_ratio", "unstable_count", "contact_force_1"])
        zeta, count = reference(mu)
        assert result["min_effective_damping_ratio"][-1] == pytest.approx(zeta, rel=1e-6, abs=1e-9)
        assert result["unstable_count"][-1] == count
