#!/usr/bin/env python3
"""A mu x K_RV stability chart of the WheelRail FMU, evaluated on a Dask distributed cluster.

The grid (mu linear over the FMU's range, K_RV logarithmic over its range, K_RL = K_RV / 2 as in
the paper's Figure 6) is cut into one task per mu row. Each worker holds one FMU instance, made on
its first task and reused with ``reset()`` for every point it evaluates; the instance lives in a
worker plugin (``FMUOnWorker``) registered once per worker, also on workers that join later.

How the FMU gets to the workers:

* default: the client reads the .fmu file and ships its bytes inside the plugin; each worker
  writes them to its local directory. Works on any cluster, the workers need no access to the
  client's files.
* ``--shared-fmu``: the workers open ``--fmu`` by its (absolute) path. Only correct when that path
  names the same file on every worker machine (a shared file system); nothing is shipped.

The helper module ``wheelrail_fmpy.py`` next to this script is sent to the workers with
``client.upload_file``. The workers need fmpy and numpy installed (the same Python environment as
the client is simplest).

    python examples/sweep_dask.py --fmu out/WheelRail-fmi2.fmu --out out/sweep_dask
    python examples/sweep_dask.py --fmu out/WheelRail-fmi2.fmu --workers 4 --points 41
    # a real cluster: `dask scheduler` on one machine, `dask worker tcp://HOST:8786 --nthreads 1`
    # on each worker machine, then
    python examples/sweep_dask.py --fmu out/WheelRail-fmi2.fmu --scheduler tcp://HOST:8786

Outputs in --out: sweep_dask.csv (mu, K_RV, min_effective_damping_ratio, unstable_count,
dominant_frequency_hz, max_growth_rate), sweep_dask.png (filled contours of zeta with the
zeta = 0 contour) and sweep_dask_workers.json (points evaluated and FMU instances made per worker).
"""
import argparse
import csv
import hashlib
import json
import os
import sys
import threading
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
HELPER = os.path.join(HERE, "wheelrail_fmpy.py")
PLUGIN = "wheelrail-fmu"
COLUMNS = ["min_effective_damping_ratio", "unstable_count", "dominant_frequency_hz", "max_growth_rate"]

try:
    from distributed import WorkerPlugin
except ImportError:  # reported in main()
    WorkerPlugin = object


class FMUOnWorker(WorkerPlugin):
    """One FMU instance per worker: made on first use, reused across tasks, freed at teardown.

    Holds either the FMU's bytes (written to the worker's local directory in ``setup``) or a path
    that is valid on every worker (shared file system). A lock serializes the instance in case a
    worker runs several threads (start workers with ``--nthreads 1`` to use one core each).
    """

    idempotent = False

    def __init__(self, fmu_bytes=None, shared_path=None, name="WheelRail.fmu"):
        if (fmu_bytes is None) == (shared_path is None):
            raise ValueError("give the FMU's bytes or a shared path, not both")
        self.fmu_bytes = fmu_bytes
        self.shared_path = shared_path
        self.name = name
        self.digest = hashlib.sha256(fmu_bytes).hexdigest()[:12] if fmu_bytes is not None else None

    def setup(self, worker):
        self.worker_address = worker.address
        self.instance = None
        self.instances_made = 0
        self.points = 0
        self.lock = threading.Lock()
        if self.fmu_bytes is not None:
            stem, ext = os.path.splitext(self.name)
            self.path = os.path.join(worker.local_directory, f"{stem}-{self.digest}{ext}")
            with open(self.path, "wb") as f:
                f.write(self.fmu_bytes)
            self.fmu_bytes = None  # the file is the copy now
        else:
            self.path = self.shared_path

    def evaluate(self, points, steps, step_size):
        from wheelrail_fmpy import WheelRailFMU

        with self.lock:
            if self.instance is None:
                self.instance = WheelRailFMU(self.path, instance_name=f"sweep@{self.worker_address}")
                self.instances_made += 1
            rows = []
            for values in points:
                rows.append(self.instance.evaluate(values, steps=steps, step_size=step_size, outputs=COLUMNS))
                self.points += 1
            return rows

    def stats(self):
        return {"instances_made": self.instances_made, "points": self.points, "fmu": self.path}

    def teardown(self, worker):
        if getattr(self, "instance", None) is not None:
            self.instance.close()
            self.instance = None


def evaluate_row(points, steps, step_size):
    """Task: evaluates `points` (dicts of start values) with this worker's FMU instance."""
    from distributed import get_worker

    worker = get_worker()
    return worker.address, worker.plugins[PLUGIN].evaluate(points, steps, step_size)


def worker_stats(dask_worker):
    plugin = dask_worker.plugins.get(PLUGIN)
    return plugin.stats() if plugin is not None else None


def grid(path, mu_points, krv_points):
    """mu over the FMU's [min, max] and K_RV log-spaced over its [min, max] (K_RL = K_RV / 2
    must stay inside K_RL's range too)."""
    from fmpy import read_model_description

    md = read_model_description(path)
    var = {v.name: v for v in md.modelVariables}

    def limits(name):
        return float(var[name].min), float(var[name].max)

    mu_lo, mu_hi = limits("mu")
    k_lo, k_hi = limits("K_RV")
    kl_lo, kl_hi = limits("K_RL")
    k_lo, k_hi = max(k_lo, 2 * kl_lo), min(k_hi, 2 * kl_hi)
    mu = np.linspace(mu_lo, mu_hi, mu_points)
    krv = np.clip(np.geomspace(k_lo, k_hi, krv_points), k_lo, k_hi)
    return md.fmiVersion, mu, krv


def plot(path, mu, krv, zeta, title):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.colors import TwoSlopeNorm

    fig, ax = plt.subplots(figsize=(7.0, 5.0))
    lo, hi = float(np.nanmin(zeta)), float(np.nanmax(zeta))
    norm = TwoSlopeNorm(vcenter=0.0, vmin=min(lo, -1e-12), vmax=max(hi, 1e-12))
    k, m = np.meshgrid(krv, mu)
    levels = np.unique(np.concatenate([np.linspace(min(lo, 0.0), 0.0, 11), np.linspace(0.0, max(hi, 0.0), 6)]))
    filled = ax.contourf(k, m, zeta, levels=levels if len(levels) > 2 else 20, cmap="RdBu", norm=norm)
    cb = fig.colorbar(filled, ax=ax)
    cb.set_label("min effective damping ratio ζ (red: unstable)")
    if lo < 0.0 < hi:
        zero = ax.contour(k, m, zeta, levels=[0.0], colors="black", linewidths=1.5)
        ax.clabel(zero, fmt={0.0: "ζ = 0"}, fontsize=8)
    ax.set_xscale("log")
    ax.set_xlabel("K_RV (N/m), K_RL = K_RV / 2")
    ax.set_ylabel("μ")
    ax.set_title(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--fmu", default="out/WheelRail-fmi2.fmu", help="the WheelRail FMU (FMI 2.0 or 3.0)")
    p.add_argument("--out", default="out/sweep_dask", help="output directory")
    p.add_argument("--points", type=int, default=21, help="grid points per axis (default 21)")
    p.add_argument("--mu-points", type=int, help="points along mu (default --points)")
    p.add_argument("--krv-points", type=int, help="points along K_RV (default --points)")
    p.add_argument("--steps", type=int, default=1, help="communication steps per point (default 1)")
    p.add_argument("--step-size", type=float, default=1e-3, help="communication step in s (default 1e-3)")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="address of a running Dask scheduler (tcp://host:8786); default: a LocalCluster")
    p.add_argument("--workers", type=int, default=2, help="LocalCluster workers (default 2, one thread each)")
    p.add_argument("--shared-fmu", action="store_true",
                   help="workers open --fmu by path (it must be the same file on every worker) "
                        "instead of receiving its bytes")
    a = p.parse_args(argv)
    mu_points = a.mu_points or a.points
    krv_points = a.krv_points or a.points
    if mu_points < 2 or krv_points < 2 or a.steps < 1 or not a.step_size > 0 or a.workers < 1:
        p.error("grid axes need >= 2 points, --steps >= 1, --step-size > 0, --workers >= 1")
    if not os.path.isfile(a.fmu):
        p.error(f"no FMU at {a.fmu} (build one with `wheelrail fmu` or `wheelrail study`)")
    try:
        from distributed import Client, LocalCluster
    except ImportError:
        p.error("needs Dask distributed: pip install 'dask[distributed]'")

    fmu_path = os.path.abspath(a.fmu)
    version, mu, krv = grid(fmu_path, mu_points, krv_points)
    os.makedirs(a.out, exist_ok=True)

    t0 = time.perf_counter()
    cluster = None
    if a.scheduler:
        client = Client(a.scheduler)
    else:
        cluster = LocalCluster(n_workers=a.workers, threads_per_worker=1, processes=True,
                               dashboard_address=None)
        client = Client(cluster)
    try:
        client.upload_file(HELPER)
        if a.shared_fmu:
            plugin = FMUOnWorker(shared_path=fmu_path)
        else:
            with open(fmu_path, "rb") as f:
                plugin = FMUOnWorker(fmu_bytes=f.read(), name=os.path.basename(fmu_path))
        client.register_plugin(plugin, name=PLUGIN)
        n_workers = len(client.scheduler_info()["workers"])
        print(f"{fmu_path}: FMI {version}; {n_workers} workers at {client.scheduler.address}")

        rows = [[{"mu": float(m), "K_RV": float(k), "K_RL": float(k) / 2.0} for k in krv] for m in mu]
        futures = client.map(evaluate_row, rows, steps=a.steps, step_size=a.step_size, pure=False)
        results = client.gather(futures)
        stats = client.run(worker_stats)
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    elapsed = time.perf_counter() - t0

    zeta = np.empty((len(mu), len(krv)))
    by_address = {}
    with open(os.path.join(a.out, "sweep_dask.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["mu", "K_RV"] + COLUMNS)
        for i, (address, outs) in enumerate(results):
            by_address[address] = by_address.get(address, 0) + len(outs)
            for j, out in enumerate(outs):
                zeta[i, j] = out["min_effective_damping_ratio"]
                w.writerow([repr(float(mu[i])), repr(float(krv[j]))] + [out[c] for c in COLUMNS])
    report = {address: {**(s or {}), "points_in_results": by_address.get(address, 0)}
              for address, s in stats.items()}
    with open(os.path.join(a.out, "sweep_dask_workers.json"), "w") as f:
        json.dump({"fmi_version": version, "grid": [len(mu), len(krv)], "seconds": elapsed,
                   "workers": report}, f, indent=2)
    plot(os.path.join(a.out, "sweep_dask.png"), mu, krv, zeta,
         f"Stability chart through the FMU (FMI {version}): {len(mu)} × {len(krv)} points, "
         f"{n_workers} Dask workers")
    unstable = int(np.sum(zeta < 0))
    print(f"{zeta.size} points in {elapsed:.1f} s: {unstable} unstable; ζ from {zeta.min():.4g} to {zeta.max():.4g}")
    for address, r in sorted(report.items()):
        print(f"  {address}: {r.get('points', 0)} points, {r.get('instances_made', 0)} FMU instance(s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
