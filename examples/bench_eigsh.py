#!/usr/bin/env python3
"""wheelrail's real modes against SciPy's eigsh (ARPACK, shift-invert) on the same matrices.

Both sides solve K φ = ω² M φ for the same lowest modes of the matrices that
``wheelrail export --mtx DIR`` writes (M.mtx, K.mtx; C.mtx and Kf.mtx are not used):

  wheelrail   ``wheelrail modes --matrices DIR --count N --json FILE``: spectrum slicing with
              shift-invert block Lanczos on faer's sparse LDLᵀ, all modes certified by the
              Sturm count, residuals ≤ 1e-6. Timed as the wall clock of the process, which
              includes reading all four .mtx files (that part is estimated from the progress
              lines on stderr and reported); peak RSS from wait4.
  eigsh       ``scipy.sparse.linalg.eigsh(K, k=N, M=M, sigma=-(2π·1 Hz)², which="LM", tol=TOL)``
              with eigenvectors, on matrices read with scipy.io.mmread (the read is timed apart
              and excluded). K − σM is factored once with splu, exactly as eigsh does inside
              (SuperLU, COLAMD), and handed to eigsh as OPinv, so that the factorization and the
              ARPACK iteration are timed separately; eigsh time = splu + ARPACK.

With --fmax HZ wheelrail runs first with ``--fmax`` and its Sturm count becomes eigsh's k.
The residual of both is wheelrail's ‖Kφ − ω²Mφ‖ / max(‖Kφ‖, max(|ω²|, |σ|)·‖Mφ‖), which is
‖Kφ − ω²Mφ‖ / ‖Kφ‖ except for rigid-body modes; eigsh's is computed here. Frequencies are
compared mode by mode (both sorted): the largest |f_wheelrail − f_eigsh| / |f_eigsh|.

Threads: --threads T (default 1) sets RAYON_NUM_THREADS for wheelrail (``modes`` runs faer on
rayon's global pool, all cores unless told otherwise) and OMP_NUM_THREADS, OPENBLAS_NUM_THREADS
and MKL_NUM_THREADS for this process before NumPy is loaded (SuperLU itself is sequential; the
BLAS under SuperLU and ARPACK is not). A markdown table goes to stdout, --json FILE gets the
numbers. --eigsh-limit S stops eigsh after S seconds and reports its time as a lower bound.
wheelrail's factorization and solve counters are shown for one thread only (with more, its
progress lines give them per lane of slices).

    tests/python/.venv/bin/python examples/bench_eigsh.py --model examples/short_track.toml \\
        --fmax 2400 --out out/eigsh_short
    tests/python/.venv/bin/python examples/bench_eigsh.py --count 300 --out out/eigsh_default
"""
import argparse
import json
import math
import os
import re
import resource
import subprocess
import sys
import time

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))
SIGMA = -(2 * math.pi * 1.0) ** 2  # wheelrail's default lower end of the spectrum (1 Hz below 0)
# "[   12.3 s] slice ...; 10.1 s: factor 1.2 (5), solve 3.4 (96 cols), orth ..., ritz ..., ..."
SLICE = re.compile(r"^\[\s*([\d.]+) s\] slice .*; ([\d.]+) s: factor ([\d.]+) \((\d+)\), "
                   r"solve ([\d.]+) \((\d+) cols\)", re.M)


def parse_args(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--bin", default=os.path.join(ROOT, "target", "release", "wheelrail"))
    p.add_argument("--model", help="model file (TOML); the built-in model when omitted")
    p.add_argument("--set", action="append", default=[], metavar="NAME=VALUE")
    n = p.add_mutually_exclusive_group(required=True)
    n.add_argument("--count", type=int, help="number of lowest modes")
    n.add_argument("--fmax", type=float, help="all modes below this frequency (Hz)")
    p.add_argument("--out", required=True, help="directory for the matrices and wheelrail's JSON")
    p.add_argument("--tol", type=float, default=1e-6, help="eigsh tol (default 1e-6)")
    p.add_argument("--threads", type=int, default=1, help="threads of both sides (default 1)")
    p.add_argument("--json", help="also write the results to this file")
    p.add_argument("--eigsh-limit", type=float, metavar="S",
                   help="stop eigsh after S seconds (splu included) and report the bound")
    return p.parse_args(argv)


def say(msg):
    print(f"[{time.strftime('%H:%M:%S')}] {msg}", file=sys.stderr, flush=True)


class Stopped(Exception):
    """eigsh ran past --eigsh-limit."""


def run_child(cmd, env):
    """Runs cmd; returns (wall seconds, peak RSS in MiB, stderr). Raises on failure."""
    t0 = time.perf_counter()
    p = subprocess.Popen(cmd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    err = p.stderr.read()
    _, status, usage = os.wait4(p.pid, 0)
    wall = time.perf_counter() - t0
    p.returncode = os.waitstatus_to_exitcode(status)
    if p.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed ({p.returncode}):\n{err}")
    return wall, usage.ru_maxrss / 1024, err


def residuals(k, m, x, w2, floor, chunk=64):
    """wheelrail's relative residual of each pair (column of x, entry of w2)."""
    import numpy as np
    out = []
    for s in range(0, x.shape[1], chunk):
        xs = x[:, s:s + chunk]
        kx, mx = k @ xs, m @ xs
        r = np.linalg.norm(kx - mx * w2[s:s + chunk], axis=0)
        den = np.maximum(np.linalg.norm(kx, axis=0),
                         np.maximum(np.abs(w2[s:s + chunk]), floor) * np.linalg.norm(mx, axis=0))
        out.append(r / den)
    return np.concatenate(out)


def main(argv=None):
    a = parse_args(argv)
    threads = str(a.threads)
    for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ[var] = threads  # before NumPy loads its BLAS
    import numpy as np
    import scipy
    import scipy.io
    import scipy.sparse.linalg as sla

    os.makedirs(a.out, exist_ok=True)
    env = dict(os.environ, RAYON_NUM_THREADS=threads)
    model = (["--model", a.model] if a.model else []) + [x for s in a.set for x in ("--set", s)]
    t_export, _, _ = run_child([a.bin, "export", "--mtx", a.out] + model, env)
    say(f"export: {t_export:.1f} s")

    # wheelrail
    report = os.path.join(a.out, "modes.json")
    which = ["--count", str(a.count)] if a.count else ["--fmax", str(a.fmax)]
    wr_wall, wr_rss, log = run_child(
        [a.bin, "modes", "--matrices", a.out, *which, "--json", report], env)
    ours = json.load(open(report))
    slices = SLICE.findall(log)
    if not slices:
        raise SystemExit(f"no slice lines in wheelrail's progress output:\n{log}")
    # Time before the solve started (reading the files), and the counters of the last slice:
    # the whole run's with one thread, only one lane's when lanes of slices run in parallel.
    wr_read = float(slices[0][0]) - float(slices[0][1])
    wr_factor, wr_nfactor, wr_solves = float(slices[-1][2]), int(slices[-1][3]), int(slices[-1][5])
    if a.threads > 1:
        wr_factor, wr_nfactor, wr_solves = math.nan, None, None
    k_modes = a.count or ours["sturm_count"]
    say(f"wheelrail: {k_modes} modes in {wr_wall:.1f} s")
    f_wr = np.array(ours["frequencies_hz"][:k_modes])

    # eigsh
    t0 = time.perf_counter()
    K = scipy.io.mmread(os.path.join(a.out, "K.mtx")).tocsc()
    M = scipy.io.mmread(os.path.join(a.out, "M.mtx")).tocsc()
    t_read = time.perf_counter() - t0
    rss_read = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    t_start = time.perf_counter()
    lu = sla.splu((K - SIGMA * M).tocsc())  # what eigsh's SpLuInv does
    t_splu = time.perf_counter() - t_start
    say(f"mmread: {t_read:.1f} s, splu: {t_splu:.1f} s; eigsh k={k_modes} ...")
    n_solves = 0

    def solve(x):
        nonlocal n_solves
        if a.eigsh_limit and time.perf_counter() - t_start > a.eigsh_limit:
            raise Stopped
        n_solves += 1
        return lu.solve(np.asarray(x, dtype=float))

    op = sla.LinearOperator(K.shape, matvec=solve, dtype=float)
    try:
        w2, x = sla.eigsh(K, k=k_modes, M=M, sigma=SIGMA, which="LM", tol=a.tol, OPinv=op)
        stopped = False
    except Stopped:
        stopped = True
        say(f"eigsh stopped after {a.eigsh_limit:.0f} s and {n_solves} solves")
    t_eigsh = time.perf_counter() - t_start
    t_arpack = t_eigsh - t_splu
    rss_py = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    if stopped:  # no modes: the frequencies and residuals are not compared
        f_sp, res_sp = np.full(k_modes, np.nan), np.full(k_modes, np.nan)
    else:
        order = np.argsort(w2)
        w2, x = w2[order], x[:, order]
        f_sp = np.sign(w2) * np.sqrt(np.abs(w2)) / (2 * math.pi)
        res_sp = residuals(K, M, x, w2, abs(SIGMA))

    r = {
        "dofs": K.shape[0], "nnz_K": int(K.nnz), "modes": int(k_modes),
        "sturm_count": ours["sturm_count"], "f_max_hz": float(f_wr[-1]), "eigsh_stopped": stopped,
        "threads": a.threads, "eigsh_tol": a.tol, "scipy": scipy.__version__,
        "export_s": t_export,
        "wheelrail_wall_s": wr_wall, "wheelrail_read_s": wr_read,
        "wheelrail_factor_s": wr_factor, "wheelrail_factorizations": wr_nfactor,
        "wheelrail_solves": wr_solves, "wheelrail_rss_mib": wr_rss,
        "wheelrail_max_residual": float(max(ours["residuals"][:k_modes])),
        "eigsh_s": t_eigsh, "eigsh_splu_s": t_splu, "eigsh_arpack_s": t_arpack,
        "eigsh_read_s": t_read, "eigsh_solves": n_solves,
        "eigsh_lu_nnz": int(lu.L.nnz + lu.U.nnz),
        "eigsh_rss_mib": rss_py, "eigsh_rss_after_read_mib": rss_read,
        "eigsh_max_residual": float(res_sp.max()),
        "speedup": t_eigsh / wr_wall,  # a lower bound if eigsh was stopped
        "max_rel_freq_diff": float(np.max(np.abs(f_wr - f_sp) / np.abs(f_sp))),
    }
    if a.json:
        with open(a.json, "w") as f:
            json.dump(r, f, indent=1)

    print(f"{r['dofs']} DOF, nnz(K) {r['nnz_K']}, {r['modes']} modes (up to {r['f_max_hz']:.1f} Hz), "
          f"{a.threads} thread(s) each (RAYON_NUM_THREADS, OMP/OPENBLAS/MKL_NUM_THREADS), "
          f"SciPy {scipy.__version__}, eigsh tol {a.tol:g}\n")
    print("| | wheelrail `modes` | SciPy `eigsh` |\n|---|---|---|")
    more = "> " if stopped else ""  # eigsh stopped: its time is a bound
    rows = [
        ("time (s)", f"{wr_wall:.1f} (wall, reading the .mtx files ≈ {wr_read:.1f} included)",
         f"{more}{t_eigsh:.1f} (splu {t_splu:.1f} + ARPACK {more}{t_arpack:.1f})"
         + (", stopped" if stopped else "")),
        ("factorizations", f"{wr_nfactor}, {wr_factor:.1f} s (LDLᵀ)" if wr_nfactor else "—",
         f"1, {t_splu:.1f} s (LU, nnz(L+U) {r['eigsh_lu_nnz'] / 1e6:.1f} M)"),
        ("right-hand sides solved", f"{wr_solves or '—'}", f"{n_solves}"),
        ("reading the matrices (s)", f"{wr_read:.1f} (M, K, C, Kf; in the time)",
         f"{t_read:.1f} (M, K with mmread; not in the time)"),
        ("peak RSS (MiB)", f"{wr_rss:.0f}", f"{rss_py:.0f} (process; {rss_read:.0f} after reading)"),
        ("max residual", f"{r['wheelrail_max_residual']:.1e}", f"{r['eigsh_max_residual']:.1e}"),
        ("max relative frequency difference", f"{r['max_rel_freq_diff']:.1e}", ""),
        ("eigsh time / wheelrail time", f"**{more}{r['speedup']:.2f}×**", ""),
    ]
    for name, ours_s, theirs_s in rows:
        print(f"| {name} | {ours_s} | {theirs_s} |")
    return r


if __name__ == "__main__":
    main(sys.argv[1:])
