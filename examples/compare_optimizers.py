#!/usr/bin/env python3
"""wheelrail's minimax optimizer against scipy's, on one FMU and one objective.

The objective is the one ``wheelrail optimize --fmu`` minimizes: the worst case over the problem's
scenarios of -min_effective_damping_ratio (objective kind ``damping_ratio``) or of
max_growth_rate (``growth_rate``), over the design variables in unit variables z in [0, 1]^n:
z = ln(x/l) / ln(u/l) for a log-scaled variable with bounds [l, u], z = (x - l)/(u - l)
otherwise. A scenario whose band holds no mode (dominant_frequency_hz = 0) contributes -inf,
as in wheelrail. Every value is evaluated through the FMU with FMPy, one instance reused with
reset(): start values, initialization, one step, outputs.

Methods:

  wheelrail        ``wheelrail optimize --reduced R --problem FILE --samples N --starts N --json -``
                   on the FMU's own reduced model R (from its resources/), with wheelrail's
                   eigenvalue sensitivities: the global phase (corners and Halton points), then
                   the trust-region SQP. Its optimum is evaluated again through the FMU, and that
                   value is the one in the table. Left out (--no-native) for an FMU without a
                   reduced model of wheelrail's.
  wheelrail_fmu    ``wheelrail optimize --fmu FMU [--problem FILE] --samples N --starts N --json -``
                   (the same method as a black box: sensitivities by central differences through
                   the FMU)
  differential_evolution   scipy.optimize.differential_evolution in z, fixed --seed,
                   polish=False, the start point in the initial population
  nelder_mead      scipy.optimize.minimize(method="Nelder-Mead") in z from the start point,
                   bounded, initial simplex of edge 0.1 (as wheelrail's own Nelder-Mead)

Evaluations are model evaluations: one per scenario and design point, finite differences
included (wheelrail's count); FMU runs for every method but ``wheelrail``, whose evaluations are
of the reduced model the FMU wraps. The table (method, evaluations, best objective, optimum parameters) is
printed and written to --out as compare_optimizers.csv and compare_optimizers.json (with the
initial objective, the settings and each method's best-so-far history).

    python examples/compare_optimizers.py --fmu out/WheelRail-fmi3.fmu --out out/compare
    python examples/compare_optimizers.py --fmu out/WheelRail-fmi2.fmu --problem problem.toml \\
        --de-popsize 8 --de-maxiter 20 --wheelrail target/release/wheelrail

Without --problem the built-in problem is used (below, as in optimizer/src/optimize/
problem_file.rs), without its rail-deflection constraint, which needs wheelrail's
finite-element track and which ``wheelrail optimize --fmu`` leaves out as well; the problem
wheelrail reports is checked against the one used here.
"""
import argparse
import csv
import json
import math
import os
import subprocess
import sys
import tempfile
import time
import zipfile

try:
    import tomllib
except ModuleNotFoundError:  # Python < 3.11
    import tomli as tomllib

import numpy as np
from scipy.optimize import differential_evolution, minimize

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from wheelrail_fmpy import WheelRailFMU  # noqa: E402

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))

#: The built-in problem of `wheelrail optimize` without [constraints].
DEFAULT_PROBLEM = """
[design]
names = ["K_RV", "K_RL", "C_RV", "C_RL"]
bounds = [[1.0e7, 5.0e8], [5.0e6, 2.5e8], [5000.0, 2.5e5], [5200.0, 2.6e5]]
log = true
initial = [5.0e7, 2.5e7, 5000.0, 5200.0]

[[scenario]]
mu = 0.3
sliding = true

[[scenario]]
mu = 0.4
sliding = true

[[scenario]]
mu = 0.5
sliding = true

[[scenario]]
mu = 0.6
sliding = true

[objective]
kind = "damping_ratio"
"""

#: One communication step per evaluation, as wheelrail's FmuStability takes (s).
STEP_SIZE = 1e-4
OUTPUTS = ["min_effective_damping_ratio", "max_growth_rate", "dominant_frequency_hz"]


class Problem:
    """Design variables, scenarios and objective kind of a wheelrail problem file."""

    def __init__(self, text, source="the built-in problem"):
        raw = tomllib.loads(text)
        if raw.get("constraints"):
            raise SystemExit(f"{source}: [constraints] need wheelrail's finite-element track; "
                             "an FMU does not provide it (wheelrail optimize --fmu refuses it too)")
        d = raw["design"]
        self.names = list(d["names"])
        n = len(self.names)
        self.bounds = [tuple(map(float, b)) for b in d["bounds"]]
        log = d.get("log", False)
        self.log = [bool(log)] * n if isinstance(log, bool) else [bool(v) for v in log]
        initial = d.get("initial")
        if initial is None:
            initial = [math.sqrt(lo * hi) if lg else 0.5 * (lo + hi)
                       for (lo, hi), lg in zip(self.bounds, self.log)]
        self.initial = [float(v) for v in initial]
        if not (len(self.bounds) == len(self.log) == len(self.initial) == n):
            raise SystemExit(f"{source}: design names, bounds, log and initial differ in length")
        self.scenarios = [{k: float(v) for k, v in s.items()} for s in raw.get("scenario", [])]
        self.kind = raw.get("objective", {}).get("kind", "damping_ratio")
        if self.kind not in ("damping_ratio", "growth_rate"):
            raise SystemExit(f"{source}: objective kind {self.kind!r} is not damping_ratio or growth_rate")
        if not self.names or not self.scenarios:
            raise SystemExit(f"{source}: needs at least one design variable and one scenario")

    def from_unit(self, z):
        x = []
        for zi, (lo, hi), lg in zip(np.clip(z, 0.0, 1.0), self.bounds, self.log):
            x.append(float(lo * (hi / lo) ** zi if lg else lo + zi * (hi - lo)))
        return x

    def to_unit(self, x):
        return np.array([math.log(xi / lo) / math.log(hi / lo) if lg else (xi - lo) / (hi - lo)
                         for xi, (lo, hi), lg in zip(x, self.bounds, self.log)])


class Objective:
    """The worst case over the scenarios through one FMU instance, counting FMU runs."""

    def __init__(self, fmu, problem):
        self.fmu, self.problem = fmu, problem
        self.evaluations = 0
        self.calls = 0
        self.history = []  # best so far after each call

    def at_x(self, x):
        """The objective at physical design values `x` (also counted)."""
        worst = -math.inf
        for scenario in self.problem.scenarios:
            values = dict(scenario)
            values.update(zip(self.problem.names, map(float, x)))
            out = self.fmu.evaluate(values, steps=1, step_size=STEP_SIZE, outputs=OUTPUTS)
            self.evaluations += 1
            if out["dominant_frequency_hz"] <= 0.0:  # no mode in the band
                continue
            if self.problem.kind == "damping_ratio":
                worst = max(worst, -out["min_effective_damping_ratio"])
            else:
                worst = max(worst, out["max_growth_rate"])
        return worst

    def __call__(self, z):
        f = self.at_x(self.problem.from_unit(z))
        self.calls += 1
        self.history.append(min(f, self.history[-1]) if self.history else f)
        return f

    def reset_counts(self):
        self.evaluations, self.calls, self.history = 0, 0, []


def run_wheelrail(binary, source, problem_path, search):
    """``wheelrail optimize`` on `source` (["--fmu", F] or ["--reduced", R, "--no-full-check"])."""
    cmd = [binary, "optimize", *source, "--json", "-", "--samples", str(search[0]), "--starts", str(search[1])]
    if problem_path:
        cmd += ["--problem", problem_path]
    t = time.perf_counter()
    r = subprocess.run(cmd, capture_output=True, text=True)
    seconds = time.perf_counter() - t
    if r.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed ({r.returncode}):\n{r.stderr}")
    return json.loads(r.stdout), seconds


def check_same_problem(problem, result):
    """wheelrail's JSON describes the problem used here (bounds, scenarios, start, kind). The
    start is compared to 1e-12: wheelrail reports it after the round trip through z."""
    def close(a, b):
        return math.isclose(float(a), float(b), rel_tol=1e-12, abs_tol=0.0)

    want = {n: b for n, b in zip(problem.names, problem.bounds)}
    same = (
        result["objective_kind"] == problem.kind
        and set(result["bounds"]) == set(want)
        and all(close(v, w) for n, b in result["bounds"].items() for v, w in zip(b, want[n]))
        and len(result["scenarios"]) == len(problem.scenarios)
        and all(s.keys() == t.keys() and all(close(s[k], t[k]) for k in s)
                for s, t in zip(result["scenarios"], problem.scenarios))
        and all(close(result["initial"]["parameters"][n], x) for n, x in zip(problem.names, problem.initial))
    )
    if not same:
        raise SystemExit("wheelrail optimized another problem than the one here:\n"
                         f"  wheelrail: bounds {result['bounds']}, scenarios {result['scenarios']}, "
                         f"initial {result['initial']['parameters']}, kind {result['objective_kind']}\n"
                         f"  here:      bounds {want}, scenarios {problem.scenarios}, "
                         f"initial {problem.initial}, kind {problem.kind}")


def reduced_model_of(fmu_path, directory):
    """The FMU's resources/reduced.wrm, extracted to `directory`; None if it has none."""
    with zipfile.ZipFile(fmu_path) as z:
        if "resources/reduced.wrm" not in z.namelist():
            return None
        return z.extract("resources/reduced.wrm", directory)


def wheelrail_row(method, result, seconds, problem):
    x = [result["optimum"]["parameters"][name] for name in problem.names]
    details = {"iterations": result["iterations"], "converged": result["converged"],
               "stop_reason": result["stop_reason"]}
    if "search" in result:
        details["search"] = result["search"]
    return {"method": method, "evaluations": result["evaluations"],
            "best_objective": result["optimum"]["objective"], "parameters": dict(zip(problem.names, x)),
            "seconds": seconds, "history": result["history"], "details": details}


def initial_simplex(z0, edge=0.1):
    s = [np.array(z0, dtype=float)]
    for i in range(len(z0)):
        z = np.array(z0, dtype=float)
        z[i] = z[i] + edge if z[i] + edge <= 1.0 else z[i] - edge
        s.append(z)
    return np.array(s)


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--fmu", required=True, help="the FMU (FMI 2.0 or 3.0 Co-Simulation)")
    p.add_argument("--problem", help="problem file (TOML); the built-in problem without constraints when omitted")
    p.add_argument("--out", default="out/compare_optimizers", help="output directory")
    p.add_argument("--wheelrail", default=os.environ.get("WHEELRAIL_BIN",
                                                         os.path.join(ROOT, "target", "release", "wheelrail")),
                   help="the wheelrail binary (default $WHEELRAIL_BIN or target/release/wheelrail)")
    p.add_argument("--seed", type=int, default=1, help="differential_evolution seed (default 1)")
    p.add_argument("--de-popsize", type=int, default=10, help="differential_evolution popsize (default 10)")
    p.add_argument("--de-maxiter", type=int, default=30, help="differential_evolution maxiter (default 30)")
    p.add_argument("--de-tol", type=float, default=0.0,
                   help="differential_evolution tol (default 0: every generation up to --de-maxiter; "
                        "scipy's 0.01 stops at once where the objective varies by less than 1 %% over the box)")
    p.add_argument("--nm-maxfev", type=int, default=400,
                   help="Nelder-Mead design points at most (default 400, as wheelrail's Nelder-Mead)")
    p.add_argument("--samples", type=int, default=32,
                   help="wheelrail's global phase: sample points (default 32: the 16 corners of four "
                        "variables and 16 Halton points)")
    p.add_argument("--starts", type=int, default=1, help="wheelrail's local runs (default 1)")
    p.add_argument("--no-native", action="store_true",
                   help="leave out the run on the FMU's reduced model (wheelrail's own sensitivities)")
    a = p.parse_args(argv)
    search = (a.samples, a.starts)

    if a.problem:
        with open(a.problem) as f:
            problem = Problem(f.read(), a.problem)
    else:
        problem = Problem(DEFAULT_PROBLEM)
    os.makedirs(a.out, exist_ok=True)
    n = len(problem.names)
    z0 = problem.to_unit(problem.initial)

    with WheelRailFMU(a.fmu, instance_name="compare") as fmu:
        version = fmu.fmi_version
        objective = Objective(fmu, problem)
        f0 = objective.at_x(problem.initial)
        rows = []

        reduced = None if a.no_native else reduced_model_of(a.fmu, a.out)
        if reduced is not None:
            problem_path = a.problem
            if not problem_path:
                problem_path = os.path.join(a.out, "problem.toml")
                with open(problem_path, "w") as f:
                    f.write(DEFAULT_PROBLEM)
            result, seconds = run_wheelrail(a.wheelrail, ["--reduced", reduced, "--no-full-check"],
                                            problem_path, search)
            check_same_problem(problem, result)
            row = wheelrail_row("wheelrail", result, seconds, problem)
            # The table holds what the FMU gives at the optimum, as for the other methods.
            row["details"]["reduced_model_objective"] = row["best_objective"]
            row["best_objective"] = objective.at_x([row["parameters"][n] for n in problem.names])
            rows.append(row)

        result, seconds = run_wheelrail(a.wheelrail, ["--fmu", a.fmu], a.problem, search)
        check_same_problem(problem, result)
        rows.append(wheelrail_row("wheelrail_fmu", result, seconds, problem))

        objective.reset_counts()
        t = time.perf_counter()
        de = differential_evolution(objective, bounds=[(0.0, 1.0)] * n, seed=a.seed, popsize=a.de_popsize,
                                    maxiter=a.de_maxiter, tol=a.de_tol, polish=False, x0=z0,
                                    init="latinhypercube")
        rows.append({"method": "differential_evolution", "evaluations": objective.evaluations,
                     "best_objective": float(de.fun), "parameters": dict(zip(problem.names, problem.from_unit(de.x))),
                     "seconds": time.perf_counter() - t, "history": objective.history,
                     "details": {"objective_calls": objective.calls, "generations": int(de.nit),
                                 "message": str(de.message)}})

        objective.reset_counts()
        t = time.perf_counter()
        nm = minimize(objective, z0, method="Nelder-Mead", bounds=[(0.0, 1.0)] * n,
                      options={"initial_simplex": initial_simplex(z0), "maxfev": a.nm_maxfev,
                               "xatol": 1e-4, "fatol": 1e-6})
        rows.append({"method": "nelder_mead", "evaluations": objective.evaluations,
                     "best_objective": float(nm.fun), "parameters": dict(zip(problem.names, problem.from_unit(nm.x))),
                     "seconds": time.perf_counter() - t, "history": objective.history,
                     "details": {"objective_calls": objective.calls, "iterations": int(nm.nit),
                                 "message": str(nm.message)}})

    print(f"{a.fmu} (FMI {version}), objective {problem.kind} over {len(problem.scenarios)} scenarios; "
          f"initial objective {f0:.8e}")
    header = f"{'method':<24} {'evaluations':>11} {'best objective':>16} " + \
        " ".join(f"{name:>12}" for name in problem.names) + f" {'seconds':>8}"
    print(header)
    for r in rows:
        print(f"{r['method']:<24} {r['evaluations']:>11} {r['best_objective']:>16.8e} "
              + " ".join(f"{r['parameters'][name]:>12.5e}" for name in problem.names)
              + f" {r['seconds']:>8.2f}")

    with open(os.path.join(a.out, "compare_optimizers.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["method", "evaluations", "best_objective", *problem.names, "seconds"])
        for r in rows:
            w.writerow([r["method"], r["evaluations"], repr(float(r["best_objective"])),
                        *(repr(float(r["parameters"][name])) for name in problem.names), f"{r['seconds']:.3f}"])
    report = {
        "fmu": os.path.abspath(a.fmu), "fmi_version": version,
        "problem": {"names": problem.names, "bounds": problem.bounds, "log": problem.log,
                    "initial": problem.initial, "scenarios": problem.scenarios, "objective": problem.kind},
        "initial_objective": f0,
        "settings": {"seed": a.seed, "de_popsize": a.de_popsize, "de_maxiter": a.de_maxiter, "de_tol": a.de_tol,
                     "nm_maxfev": a.nm_maxfev, "step_size": STEP_SIZE, "samples": a.samples,
                     "starts": a.starts},
        "methods": rows,
    }
    with open(os.path.join(a.out, "compare_optimizers.json"), "w") as f:
        json.dump(report, f, indent=2)
    return report


if __name__ == "__main__":
    main()
