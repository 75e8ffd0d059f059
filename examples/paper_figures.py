#!/usr/bin/env python3
"""The parameter studies of Chen, Cui & Qian (Figures 5-9) through the WheelRail FMU with FMPy.

For each figure one FMU instance is instantiated and reused across the sweep with ``reset()``:
per point the swept parameter (and its partner) is set as a start value, the FMU is initialized,
``--steps`` communication steps of ``--step-size`` seconds are taken, and the stability outputs
are read. The FMU's stability outputs describe the parameter point (the complex modes of the
reduced model in 20-1200 Hz), so one short step is enough; more steps change nothing but the
time-domain outputs.

Figures (same axes as ``wheelrail study``, factors of the FMU's start values):

  fig5_mu    mu            0.25 .. 2  x nominal, linear
  fig6_K_RV  K_RV          0.2  .. 10 x nominal, log, with K_RL = K_RV / 2
  fig7_K_RL  K_RL          0.2  .. 10 x nominal, log, with K_RV = 5e7 N/m
  fig8_C_RV  C_RV          1    .. 50 x nominal, log, with C_RL = 5200 N s/m
  fig9_C_RL  C_RL          1    .. 50 x nominal, log, with C_RV = 5000 N s/m

Outputs in --out: figN_*.csv (the swept value(s), min_effective_damping_ratio, unstable_count,
dominant_frequency_hz, max_growth_rate) and figN_*.png.

    python examples/paper_figures.py --fmu out/WheelRail-fmi2.fmu --out out/paper_figures
    python examples/paper_figures.py --fmu out/WheelRail-fmi3.fmu --points 5 --only fig5_mu

Works with FMI 2.0 and FMI 3.0 FMUs (the version is read from modelDescription.xml).
"""
import argparse
import csv
import os
import sys
import time

import numpy as np
from fmpy import read_model_description

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from wheelrail_fmpy import WheelRailFMU  # noqa: E402

COLUMNS = ["min_effective_damping_ratio", "unstable_count", "dominant_frequency_hz", "max_growth_rate"]

# name, title, swept parameter, (from, to) factors of its start value, log axis, fixed/tied values.
# A tie is a function of the swept value; a fixed value is a number.
FIGURES = [
    ("fig5_mu", "Fig. 5: ζ against μ", "mu", (0.25, 2.0), False, {}),
    ("fig6_K_RV", "Fig. 6: ζ against K_RV (K_RL = K_RV / 2)", "K_RV", (0.2, 10.0), True,
     {"K_RL": lambda x: x / 2.0}),
    ("fig7_K_RL", "Fig. 7: ζ against K_RL (K_RV = 5e7 N/m)", "K_RL", (0.2, 10.0), True,
     {"K_RV": 5.0e7}),
    ("fig8_C_RV", "Fig. 8: ζ against C_RV (C_RL = 5200 N s/m)", "C_RV", (1.0, 50.0), True,
     {"C_RL": 5200.0}),
    ("fig9_C_RL", "Fig. 9: ζ against C_RL (C_RV = 5000 N s/m)", "C_RL", (1.0, 50.0), True,
     {"C_RV": 5000.0}),
]

UNITS = {"mu": "", "K_RV": "N/m", "K_RL": "N/m", "C_RV": "N s/m", "C_RL": "N s/m"}


def axis(fmu, param, factors, log, points):
    """The sweep values: factors of the start value, kept inside the variable's [min, max]."""
    nominal = fmu.default(param)
    lo, hi = nominal * factors[0], nominal * factors[1]
    values = np.geomspace(lo, hi, points) if log else np.linspace(lo, hi, points)
    vmin, vmax = fmu.limits(param)
    return np.clip(values, vmin if vmin is not None else -np.inf, vmax if vmax is not None else np.inf)


def run_figure(path, figure, points, steps, step_size):
    name, _title, param, factors, log, others = figure
    rows = []
    with WheelRailFMU(path, instance_name=name) as fmu:
        for x in axis(fmu, param, factors, log, points):
            values = {param: float(x)}
            for other, v in others.items():
                values[other] = float(v(x) if callable(v) else v)
            out = fmu.evaluate(values, steps=steps, step_size=step_size, outputs=COLUMNS)
            rows.append({**values, **out})
    return rows


def write_csv(path, rows):
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        for r in rows:
            w.writerow({k: repr(v) if isinstance(v, float) else v for k, v in r.items()})


def plot(path, figure, rows, fmi_version):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    name, title, param, _factors, log, _others = figure
    x = np.array([r[param] for r in rows])
    zeta = np.array([r["min_effective_damping_ratio"] for r in rows])
    freq = np.array([r["dominant_frequency_hz"] for r in rows])
    unstable = np.array([r["unstable_count"] > 0 for r in rows])

    fig, (ax, axf) = plt.subplots(2, 1, figsize=(6.4, 6.0), sharex=True,
                                  gridspec_kw={"height_ratios": [2, 1]})
    ax.plot(x, zeta, "-", color="tab:blue", lw=1.2)
    if unstable.any():
        ax.plot(x[unstable], zeta[unstable], "o", color="tab:red", ms=5, label="unstable (ζ < 0)")
    if (~unstable).any():
        ax.plot(x[~unstable], zeta[~unstable], "o", mfc="white", color="tab:blue", ms=5, label="stable")
    note = None
    if zeta.min() <= 0.0 <= zeta.max():
        ax.axhline(0.0, color="black", lw=0.8)
    else:
        # Keep the variation visible: the zero line would flatten a one-signed curve.
        note = "ζ = 0 is off the axis"
    ax.set_ylabel("min effective damping ratio ζ")
    ax.set_title(f"{title}  (FMI {fmi_version})", fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8, loc="best", title=note, title_fontsize=8)
    ax.ticklabel_format(axis="y", style="sci", scilimits=(-2, 2), useOffset=False)

    axf.plot(x, freq, "s-", color="tab:gray", ms=4)
    axf.set_ylabel("dominant frequency (Hz)")
    axf.ticklabel_format(axis="y", style="plain", useOffset=False)
    unit = UNITS.get(param, "")
    axf.set_xlabel(f"{param} ({unit})" if unit else param)
    axf.grid(True, which="both", alpha=0.3)
    if log:
        axf.set_xscale("log")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--fmu", default="out/WheelRail-fmi2.fmu", help="the WheelRail FMU (FMI 2.0 or 3.0)")
    p.add_argument("--out", default="out/paper_figures", help="output directory")
    p.add_argument("--points", type=int, default=17, help="points per figure (default 17)")
    p.add_argument("--steps", type=int, default=1, help="communication steps per point (default 1)")
    p.add_argument("--step-size", type=float, default=1e-3, help="communication step in s (default 1e-3)")
    p.add_argument("--only", action="append", metavar="NAME",
                   help="run only this figure (fig5_mu, fig6_K_RV, ...); repeatable")
    a = p.parse_args(argv)
    if a.points < 2 or a.steps < 1 or not a.step_size > 0:
        p.error("--points must be >= 2, --steps >= 1 and --step-size > 0")
    if not os.path.isfile(a.fmu):
        p.error(f"no FMU at {a.fmu} (build one with `wheelrail fmu` or `wheelrail study`)")
    figures = FIGURES
    if a.only:
        known = {f[0] for f in FIGURES}
        unknown = set(a.only) - known
        if unknown:
            p.error(f"unknown figure(s) {sorted(unknown)}; known: {sorted(known)}")
        figures = [f for f in FIGURES if f[0] in a.only]

    os.makedirs(a.out, exist_ok=True)
    version = read_model_description(a.fmu).fmiVersion
    print(f"{a.fmu}: FMI {version}")
    for figure in figures:
        t0 = time.perf_counter()
        rows = run_figure(a.fmu, figure, a.points, a.steps, a.step_size)
        name, param = figure[0], figure[2]
        write_csv(os.path.join(a.out, f"{name}.csv"), rows)
        plot(os.path.join(a.out, f"{name}.png"), figure, rows, version)
        zeta = [r["min_effective_damping_ratio"] for r in rows]
        n_unstable = sum(r["unstable_count"] > 0 for r in rows)
        print(f"{name}: {len(rows)} points of {param} in {time.perf_counter() - t0:.2f} s, "
              f"ζ from {zeta[0]:.4g} to {zeta[-1]:.4g}, {n_unstable} unstable")
    return 0


if __name__ == "__main__":
    sys.exit(main())
