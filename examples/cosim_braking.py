#!/usr/bin/env python3
"""Co-simulation of a braking vehicle with the WheelRail FMU: where along the track do the wheels
slide at high enough friction for the wheel-rail system to become unstable (rail corrugation)?

The vehicle model (Python) is one wheel's share of a car, braked on a track whose adhesion limit
mu(x) changes in patches. Every communication step (--step-size, fixed) the master sends the
vehicle's state at the start of the step to the FMU (mu, sliding, train_speed, wheel_load), calls
doStep, reads the stability outputs, and advances the vehicle over the same interval. The coupling
is one-way: the FMU's small-vibration outputs do not act back on the braking.

Vehicle model (SI units; defaults in brackets):

  m    vehicle mass per wheel [7650 kg: a 61.2 t car on 8 wheels], wheel load N = m g [75.0 kN]
       (held constant: no load transfer under braking)
  J    rotational inertia per wheel [80 kg m^2: half a wheelset with axle-mounted brake discs]
  r    wheel rolling radius [0.42 m: 840 mm wheels]
  v0   speed at brake application [40 m/s]
  a_d  demanded deceleration [1.6 m/s^2, an emergency brake: adhesion demand a_d / g = 0.163],
       reached by a linear build-up of the brake torque over t_ramp [1.5 s]. The brake torque is
       T_b = (m + J / r^2) a_d r, so a rolling wheel decelerates the vehicle at a_d.
  mu(x) adhesion limit along the track, piecewise constant [dry 0.40 to 150 m, wet 0.15 to 230 m,
       contaminated (leaf film) 0.05 to 260 m, sanded 0.50 to 300 m, dry 0.40 beyond]

  rolling (wheel and rail adhere, omega r = v): m_eff dv/dt = -T_b / r with m_eff = m + J / r^2;
       the creep force needed is F = m a_d(t). When F exceeds the adhesion mu(x) N the wheel slides.
  sliding (omega r < v): the creep force saturates at F = mu(x) N;
       m dv/dt = -mu N,   J domega/dt = mu N r - T_b   (omega >= 0: the wheel may lock).
       The wheel rolls again when its peripheral speed omega r has caught up with v and the brake
       demand is within the adhesion.

There is no wheel-slide protection, so a wheel that starts sliding on a low-adhesion patch stays
braked, slows down (or locks) and slides on into the next patch; on a high-adhesion patch it is
spun up again by mu N r > T_b and slides at high mu until it has caught up. That last phase is the
one the paper links to corrugation: sliding (friction coupling on) with mu above the instability
threshold. The vehicle is integrated exactly (constant accelerations) over --substeps sub-steps of
each communication step, with mu(x) evaluated per sub-step.

Outputs in --out: cosim_braking.csv (one row per communication step: time, distance_m and the
inputs sent at the start of the step, the slip velocity and forces, then the FMU's outputs after
the step) and cosim_braking.png (speed, mu, sliding, zeta, corrugation wavelength and growth index
over distance).

    python examples/cosim_braking.py --fmu out/WheelRail-fmi2.fmu --out out/cosim_braking
    python examples/cosim_braking.py --fmu out/WheelRail-fmi3.fmu --patches "0:0.4,100:0.15,200:0.4"

The FMU's contact forces are linear small-vibration outputs and grow without bound while the
system is unstable, so this study reads the stability outputs only.
"""
import argparse
import csv
import math
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from wheelrail_fmpy import WheelRailFMU  # noqa: E402

G = 9.81
DEFAULT_PATCHES = "0:0.40,150:0.15,230:0.05,260:0.50,300:0.40"
FMU_OUTPUTS = ["min_effective_damping_ratio", "unstable_count", "dominant_frequency_hz",
               "max_growth_rate", "corrugation_wavelength_m", "growth_index"]


def parse_patches(text):
    """"x0:mu0,x1:mu1,..." (start in m, adhesion limit) -> sorted [(x, mu)], starting at 0."""
    patches = []
    for item in text.split(","):
        x, mu = item.split(":")
        patches.append((float(x), float(mu)))
    patches.sort()
    if not patches or patches[0][0] > 0.0:
        raise ValueError("the first patch must start at 0 m")
    if any(mu < 0.0 for _, mu in patches):
        raise ValueError("adhesion limits must be >= 0")
    return patches


class Vehicle:
    """One wheel's share of a braking vehicle (see the module docstring for the equations)."""

    def __init__(self, patches, mass=7650.0, inertia=80.0, radius=0.42, v0=40.0, decel=1.6,
                 ramp=1.5):
        self.patches = patches
        self.m, self.J, self.r = mass, inertia, radius
        self.N = mass * G
        self.m_eff = mass + inertia / radius**2
        self.decel, self.ramp = decel, ramp
        self.t, self.x, self.v = 0.0, 0.0, v0
        self.omega = v0 / radius
        self.sliding = False

    def mu(self, x=None):
        x = self.x if x is None else x
        mu = self.patches[0][1]
        for start, m in self.patches:
            if x >= start:
                mu = m
        return mu

    def demand(self, t=None):
        """Demanded deceleration a_d(t) (m/s^2) from the brake build-up."""
        t = self.t if t is None else t
        return self.decel * min(1.0, t / self.ramp) if self.ramp > 0 else self.decel

    def brake_torque(self, t=None):
        return self.m_eff * self.demand(t) * self.r

    def needed_force(self, t=None):
        """Creep force a rolling wheel needs for the demanded deceleration (N)."""
        return self.m * self.demand(t)

    def creep_force(self):
        """Braking force at the contact now (N): the demand while rolling, mu N while sliding."""
        return self.mu() * self.N if self.sliding else self.needed_force()

    def slip_velocity(self):
        return self.v - self.omega * self.r

    def advance(self, dt):
        """Advances by dt with the accelerations held at their values at the start of dt."""
        mu, t = self.mu(), self.t
        if not self.sliding and self.needed_force(t) > mu * self.N:
            self.sliding = True
        if self.sliding:
            a = mu * self.N / self.m
            alpha = (mu * self.N * self.r - self.brake_torque(t)) / self.J
        else:
            a = self.brake_torque(t) / (self.r * self.m_eff)
            alpha = a / self.r
        if a * dt > self.v:  # comes to rest within dt
            dt_stop = self.v / a if a > 0 else dt
            self.x += 0.5 * self.v * dt_stop
            self.v, self.omega, self.t = 0.0, 0.0, t + dt
            self.sliding = False
            return
        self.x += self.v * dt - 0.5 * a * dt * dt
        self.v -= a * dt
        self.omega = max(0.0, self.omega + alpha * dt)
        self.t = t + dt
        over = self.needed_force(self.t) > self.mu() * self.N  # at the new position and time
        if self.sliding:
            if self.omega * self.r >= self.v:  # slip closed: adhesion regained if the demand fits
                self.omega = self.v / self.r
                self.sliding = over
        else:
            self.omega = self.v / self.r
            self.sliding = over


def run(fmu_path, vehicle, step_size, substeps, max_steps, v_stop):
    rows = []
    with WheelRailFMU(fmu_path, instance_name="braking") as fmu:
        vmax = fmu.limits("train_speed")[1]
        mu_lo, mu_hi = fmu.limits("mu")
        if vmax is not None and vehicle.v > vmax:
            raise ValueError(f"v0 = {vehicle.v} m/s is above the FMU's train_speed maximum {vmax}")
        bad = [mu for _, mu in vehicle.patches if mu < mu_lo or mu > mu_hi]
        if bad:
            raise ValueError(f"adhesion limits {bad} are outside the FMU's mu range [{mu_lo}, {mu_hi}]")

        def inputs():
            return {"mu": vehicle.mu(), "sliding": vehicle.sliding,
                    "train_speed": vehicle.v, "wheel_load": vehicle.N}

        fmu.start(inputs(), start_time=0.0)
        k = 0
        while vehicle.v > v_stop and (max_steps is None or k < max_steps):
            u = inputs()
            row = {"time": vehicle.t, "distance_m": vehicle.x, "speed_m_s": vehicle.v,
                   "wheel_speed_m_s": vehicle.omega * vehicle.r, "mu": u["mu"],
                   "sliding": int(u["sliding"]), "slip_velocity_m_s": vehicle.slip_velocity(),
                   "demanded_force_N": vehicle.needed_force(), "braking_force_N": vehicle.creep_force(),
                   "wheel_load_N": vehicle.N}
            fmu.set(u)
            fmu.step(step_size)
            for _ in range(substeps):
                vehicle.advance(step_size / substeps)
            vehicle.t = (k + 1) * step_size  # no drift of the sub-step sum
            row.update(fmu.get(FMU_OUTPUTS))
            rows.append(row)
            k += 1
    return rows


def write_csv(path, rows):
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        for r in rows:
            w.writerow({k: repr(v) if isinstance(v, float) else v for k, v in r.items()})


def plot(path, rows, patches, fmi_version):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    col = {k: np.array([r[k] for r in rows], dtype=float) for k in rows[0]}
    x = col["distance_m"]
    sliding = col["sliding"] > 0
    unstable = col["unstable_count"] > 0
    fig, axes = plt.subplots(6, 1, figsize=(8.0, 11.0), sharex=True)

    def shade(ax):
        # Sliding intervals (grey) and sliding-and-unstable intervals (red) on every panel.
        for mask, color in ((sliding, "0.85"), (sliding & unstable, "mistyrose")):
            edges = np.flatnonzero(np.diff(np.concatenate([[0], mask.astype(int), [0]])))
            for a, b in zip(edges[::2], edges[1::2]):
                ax.axvspan(x[a], x[min(b, len(x) - 1)], color=color, lw=0)

    ax = axes[0]
    shade(ax)
    ax.plot(x, col["speed_m_s"], color="tab:blue", label="vehicle speed v")
    ax.plot(x, col["wheel_speed_m_s"], "--", color="tab:orange", label="wheel peripheral speed ωr")
    ax.set_ylabel("speed (m/s)")
    ax.legend(fontsize=8, loc="upper right")

    ax = axes[1]
    shade(ax)
    ax.step(x, col["mu"], where="post", color="tab:green", label="adhesion limit μ(x)")
    ax.plot(x, col["braking_force_N"] / col["wheel_load_N"], color="black", lw=1.0,
            label="used adhesion F / N")
    ax.set_ylabel("μ")
    ax.set_ylim(0.0, max(0.05, col["mu"].max()) * 1.15)
    ax.legend(fontsize=8, loc="upper right")

    ax = axes[2]
    shade(ax)
    ax.step(x, sliding.astype(int), where="post", color="tab:gray")
    ax.set_yticks([0, 1], ["rolling", "sliding"])
    ax.set_ylim(-0.2, 1.2)

    ax = axes[3]
    shade(ax)
    ax.plot(x, col["min_effective_damping_ratio"], color="tab:purple")
    ax.axhline(0.0, color="black", lw=0.8)
    ax.set_ylabel("min ζ")

    ax = axes[4]
    shade(ax)
    lam = np.where(unstable, col["corrugation_wavelength_m"], np.nan) * 1e3
    ax.plot(x, lam, ".", color="tab:red", ms=3)
    ax.set_ylabel("corrugation\nwavelength (mm)")
    if not unstable.any():
        ax.text(0.5, 0.5, "no unstable step", transform=ax.transAxes, ha="center", fontsize=8)

    ax = axes[5]
    shade(ax)
    ax.plot(x, col["growth_index"], color="tab:red")
    ax.set_ylabel("growth index\n(e-foldings)")
    ax.set_xlabel("distance from brake application (m)")

    for start, _mu in patches[1:]:
        for a in axes:
            a.axvline(start, color="tab:green", lw=0.5, ls=":")
    t_end = rows[-1]["time"]
    axes[0].set_title(f"Braking co-simulation with the WheelRail FMU (FMI {fmi_version}): "
                      f"{len(rows)} steps, {t_end:.1f} s\n(shaded grey: sliding; red: sliding and unstable)",
                      fontsize=9)
    for a in axes:
        a.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--fmu", default="out/WheelRail-fmi2.fmu", help="the WheelRail FMU (FMI 2.0 or 3.0)")
    p.add_argument("--out", default="out/cosim_braking", help="output directory")
    p.add_argument("--step-size", type=float, default=0.01, help="communication step in s (default 0.01)")
    p.add_argument("--steps", type=int, help="stop after this many steps (default: at standstill)")
    p.add_argument("--substeps", type=int, default=10, help="vehicle sub-steps per communication step")
    p.add_argument("--v0", type=float, default=40.0, help="speed at brake application, m/s (default 40)")
    p.add_argument("--decel", type=float, default=1.6, help="demanded deceleration, m/s^2 (default 1.6)")
    p.add_argument("--ramp", type=float, default=1.5, help="brake build-up time, s (default 1.5)")
    p.add_argument("--mass", type=float, default=7650.0, help="vehicle mass per wheel, kg (default 7650)")
    p.add_argument("--inertia", type=float, default=80.0, help="rotational inertia per wheel, kg m^2 (default 80)")
    p.add_argument("--radius", type=float, default=0.42, help="wheel radius, m (default 0.42)")
    p.add_argument("--patches", default=DEFAULT_PATCHES,
                   help=f'adhesion patches "start_m:mu,..." (default "{DEFAULT_PATCHES}")')
    p.add_argument("--v-stop", type=float, default=0.5, help="end the run below this speed, m/s (default 0.5)")
    a = p.parse_args(argv)
    if not a.step_size > 0 or a.substeps < 1 or (a.steps is not None and a.steps < 1):
        p.error("--step-size must be > 0, --substeps >= 1, --steps >= 1")
    if not (a.v0 > 0 and a.decel > 0 and a.ramp >= 0 and a.mass > 0 and a.inertia > 0 and a.radius > 0):
        p.error("--v0, --decel, --mass, --inertia and --radius must be > 0, --ramp >= 0")
    if not os.path.isfile(a.fmu):
        p.error(f"no FMU at {a.fmu} (build one with `wheelrail fmu` or `wheelrail study`)")
    try:
        patches = parse_patches(a.patches)
    except ValueError as e:
        p.error(f"--patches: {e}")
    vehicle = Vehicle(patches, mass=a.mass, inertia=a.inertia, radius=a.radius, v0=a.v0,
                      decel=a.decel, ramp=a.ramp)
    os.makedirs(a.out, exist_ok=True)
    t0 = time.perf_counter()
    try:
        rows = run(a.fmu, vehicle, a.step_size, a.substeps, a.steps, a.v_stop)
    except ValueError as e:
        p.error(str(e))
    from fmpy import read_model_description

    version = read_model_description(a.fmu).fmiVersion
    write_csv(os.path.join(a.out, "cosim_braking.csv"), rows)
    plot(os.path.join(a.out, "cosim_braking.png"), rows, patches, version)
    slid = [r for r in rows if r["sliding"]]
    bad = [r for r in slid if r["unstable_count"] > 0]
    print(f"{a.fmu}: FMI {version}; {len(rows)} steps of {a.step_size} s in "
          f"{time.perf_counter() - t0:.2f} s; stopped after {rows[-1]['distance_m']:.1f} m")
    print(f"sliding over {len(slid) * a.step_size:.2f} s, unstable over {len(bad) * a.step_size:.2f} s "
          f"({(bad[0]['distance_m'] if bad else math.nan):.1f} m to "
          f"{(bad[-1]['distance_m'] if bad else math.nan):.1f} m); "
          f"growth index {rows[-1]['growth_index']:.3g}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
