"""Real modes of wheelrail against SciPy's ARPACK (scipy.sparse.linalg.eigsh, shift-invert) on the
matrices that `wheelrail export --mtx` writes: the lowest 40 frequencies of a short track with four
wheels agree to 1e-7 relative (both converge the residual to 1e-6 or better; for a symmetric
pencil the eigenvalue error is of the order of the squared residual). The benchmark script
examples/bench_eigsh.py, which times the two side by side, is checked on the same track: its
frequency comparison and its residuals of both sides."""
import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest
import scipy.io
import scipy.sparse.linalg

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
BIN = os.environ.get("WHEELRAIL_BIN") or os.path.join(ROOT, "target", "release", "wheelrail")
SMALL_TRACK = ["--set", "band_hi_hz=400", "--set", "basis_hz=800", "--set", "rail_length=6",
               "--set", "bogie_spacing=2.6", "--set", "wheelbase=1.2", "--set", "mesh_refinement=0.25"]
COUNT = 40


@pytest.fixture(scope="module")
def matrices(tmp_path_factory):
    if not os.path.exists(BIN):
        pytest.skip(f"{BIN} not built")
    out = tmp_path_factory.mktemp("mtx")
    subprocess.run([BIN, "export", "--mtx", str(out)] + SMALL_TRACK, check=True,
                   stdout=subprocess.DEVNULL)
    return out


def test_lowest_frequencies_match_arpack(matrices, tmp_path):
    report = tmp_path / "modes.json"
    subprocess.run([BIN, "modes", "--matrices", str(matrices), "--count", str(COUNT), "--json",
                    str(report)], check=True, stdout=subprocess.DEVNULL)
    ours = json.loads(report.read_text())
    assert ours["sturm_count"] >= COUNT
    assert max(ours["residuals"]) < 1e-6
    k = scipy.io.mmread(str(matrices / "K.mtx")).tocsc()
    m = scipy.io.mmread(str(matrices / "M.mtx")).tocsc()
    assert k.shape == m.shape == (ours["dofs"], ours["dofs"])
    sigma = -(2 * math.pi) ** 2
    w2 = scipy.sparse.linalg.eigsh(k, k=COUNT, M=m, sigma=sigma, which="LM", tol=1e-12,
                                   return_eigenvectors=False)
    theirs = np.sort(np.sqrt(np.abs(w2)) / (2 * math.pi))
    mine = np.array(ours["frequencies_hz"][:COUNT])
    assert np.all(np.abs(mine - theirs) <= 1e-7 * theirs), np.c_[mine, theirs]


def test_benchmark_script_compares_the_same_modes(tmp_path):
    if not os.path.exists(BIN):
        pytest.skip(f"{BIN} not built")
    report = tmp_path / "bench.json"
    r = subprocess.run([sys.executable, os.path.join(ROOT, "examples", "bench_eigsh.py"), "--bin", BIN,
                        "--count", str(COUNT), "--out", str(tmp_path / "mtx"), "--json", str(report)]
                       + SMALL_TRACK, capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, f"stdout:\n{r.stdout}\nstderr:\n{r.stderr}"
    res = json.loads(report.read_text())
    assert res["modes"] == COUNT and res["threads"] == 1
    assert res["max_rel_freq_diff"] <= 1e-7
    assert res["wheelrail_max_residual"] < 1e-6
    assert res["eigsh_max_residual"] < 1e-6
    assert res["eigsh_solves"] > 0 and res["wheelrail_solves"] > 0
    assert f"| max residual | {res['wheelrail_max_residual']:.1e} |" in r.stdout
