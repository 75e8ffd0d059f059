"""Real modes of wheelrail against SciPy's ARPACK (scipy.sparse.linalg.eigsh, shift-invert) on the
matrices that `wheelrail export --mtx` writes: the lowest 40 frequencies of a short track with four
wheels agree to 1e-7 relative (both converge the residual to 1e-6 or better; for a symmetric
pencil the eigenvalue error is of the order of the squared residual)."""
import json
import math
import os
import subprocess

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
