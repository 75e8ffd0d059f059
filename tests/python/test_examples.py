"""The scripted studies in examples/ run end to end on the synthetic FMUs (WHEELRAIL_FMU2/3 from
run.sh) with small settings, and their CSVs have the properties the studies rely on."""
import csv
import json
import os
import subprocess
import sys

import numpy as np
import pytest
from fmpy import read_model_description

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
EXAMPLES = os.path.join(ROOT, "examples")
FMUS = {2: os.environ.get("WHEELRAIL_FMU2"), 3: os.environ.get("WHEELRAIL_FMU3")}
PNG = b"\x89PNG\r\n\x1a\n"


def fmu(version):
    path = FMUS[version]
    if not path or not os.path.exists(path):
        pytest.skip(f"FMI {version} FMU not built")
    return path


def run_script(name, *args, timeout=120):
    r = subprocess.run([sys.executable, os.path.join(EXAMPLES, name), *map(str, args)],
                       capture_output=True, text=True, timeout=timeout, cwd=ROOT)
    assert r.returncode == 0, f"{name} failed\nstdout:\n{r.stdout}\nstderr:\n{r.stderr}"
    return r


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    assert rows, f"{path} is empty"
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}


def assert_png(path):
    with open(path, "rb") as f:
        assert f.read(8) == PNG, f"{path} is not a PNG"
    assert os.path.getsize(path) > 10_000  # a drawn chart, not an empty canvas


def limits(path, name):
    v = next(v for v in read_model_description(path).modelVariables if v.name == name)
    return float(v.min), float(v.max)


def assert_zeta_sign_matches_unstable_count(c):
    # ζ < 0 exactly where a mode is unstable (the outputs describe the same spectrum).
    assert np.array_equal(c["min_effective_damping_ratio"] < 0, c["unstable_count"] > 0)


# ---- paper_figures.py -------------------------------------------------------------------------

FIG_POINTS = 6
FIGS = ["fig5_mu", "fig6_K_RV", "fig7_K_RL", "fig8_C_RV", "fig9_C_RL"]


@pytest.fixture(scope="module")
def figures(tmp_path_factory):
    """Both FMUs through paper_figures.py once: {version: output directory}."""
    out = {}
    for version in (2, 3):
        if not FMUS[version] or not os.path.exists(FMUS[version]):
            continue
        d = tmp_path_factory.mktemp(f"figures{version}")
        r = run_script("paper_figures.py", "--fmu", FMUS[version], "--out", d, "--points", FIG_POINTS)
        assert f"FMI {version}.0" in r.stdout
        out[version] = d
    return out


@pytest.mark.parametrize("version", [2, 3])
def test_paper_figures_write_one_csv_and_png_per_figure(figures, version):
    path = fmu(version)
    d = figures[version]
    for name in FIGS:
        c = read_csv(d / f"{name}.csv")
        assert all(len(v) == FIG_POINTS for v in c.values())
        assert_zeta_sign_matches_unstable_count(c)
        param = name.split("_", 1)[1]
        lo, hi = limits(path, param)
        assert np.all((c[param] >= lo) & (c[param] <= hi))
        if param != "mu":  # log axes: constant ratio between neighbours
            ratio = c[param][1:] / c[param][:-1]
            assert np.allclose(ratio, ratio[0], rtol=1e-9) and ratio[0] > 1
        assert_png(d / f"{name}.png")


@pytest.mark.parametrize("version", [2, 3])
def test_paper_figures_hold_the_partner_parameter_as_the_paper_does(figures, version):
    fmu(version)
    d = figures[version]
    f6 = read_csv(d / "fig6_K_RV.csv")
    assert np.allclose(f6["K_RL"], f6["K_RV"] / 2, rtol=1e-12)
    assert np.all(read_csv(d / "fig7_K_RL.csv")["K_RV"] == 5.0e7)
    assert np.all(read_csv(d / "fig8_C_RV.csv")["C_RL"] == 5200.0)
    assert np.all(read_csv(d / "fig9_C_RL.csv")["C_RV"] == 5000.0)


@pytest.mark.parametrize("version", [2, 3])
def test_paper_figure_5_damping_falls_as_friction_rises(figures, version):
    fmu(version)
    c = read_csv(figures[version] / "fig5_mu.csv")
    mu, zeta = c["mu"], c["min_effective_damping_ratio"]
    assert np.all(np.diff(mu) > 0)
    # Stable at the low end of the sweep, unstable at the high end, and once unstable every further
    # increase of μ lowers ζ.
    assert zeta[0] > 0 > zeta[-1]
    unstable = c["unstable_count"] > 0
    first = int(np.argmax(unstable))
    assert np.all(unstable[first:])
    assert np.all(np.diff(zeta[first:]) < 0)


def test_paper_figures_agree_between_fmi_2_and_fmi_3(figures):
    if set(figures) != {2, 3}:
        pytest.skip("needs both FMUs")
    for name in FIGS:
        a, b = read_csv(figures[2] / f"{name}.csv"), read_csv(figures[3] / f"{name}.csv")
        assert a.keys() == b.keys()
        for k in a:
            assert np.array_equal(a[k], b[k]), (name, k)


# ---- sweep_dask.py ----------------------------------------------------------------------------

@pytest.mark.parametrize("version,shared", [(2, False), (3, True)])
def test_dask_sweep_grid_and_one_fmu_instance_per_worker(tmp_path, version, shared):
    path = fmu(version)
    n_mu, n_k = 5, 4
    args = ["--fmu", path, "--out", tmp_path, "--mu-points", n_mu, "--krv-points", n_k, "--workers", 2]
    run_script("sweep_dask.py", *args, *(["--shared-fmu"] if shared else []))
    c = read_csv(tmp_path / "sweep_dask.csv")
    assert list(c) == ["mu", "K_RV", "min_effective_damping_ratio", "unstable_count",
                       "dominant_frequency_hz", "max_growth_rate"]
    assert len(c["mu"]) == n_mu * n_k
    mu_lo, mu_hi = limits(path, "mu")
    assert sorted(set(c["mu"])) == pytest.approx(np.linspace(mu_lo, mu_hi, n_mu).tolist())
    assert len(set(c["K_RV"])) == n_k
    assert_zeta_sign_matches_unstable_count(c)
    # Without friction nothing is unstable; at the largest μ everything is, for every K_RV.
    assert np.all(c["unstable_count"][c["mu"] == mu_lo] == 0)
    assert np.all(c["unstable_count"][c["mu"] == mu_hi] > 0)
    # ζ is the smallest -2 Re λ / |Im λ| in the band, so at most that of the fastest-growing mode.
    zeta_dominant = -c["max_growth_rate"] / (np.pi * c["dominant_frequency_hz"])
    assert np.all(c["min_effective_damping_ratio"] <= zeta_dominant + 1e-12)

    report = json.loads((tmp_path / "sweep_dask_workers.json").read_text())
    workers = report["workers"]
    assert len(workers) == 2
    assert sum(w["points"] for w in workers.values()) == n_mu * n_k
    for w in workers.values():
        assert w["instances_made"] == (1 if w["points"] else 0)
        assert w["points"] == w["points_in_results"]
        # Shipped bytes land in each worker's own directory; a shared path is used as given.
        assert (w["fmu"] == os.path.abspath(path)) == shared
    assert_png(tmp_path / "sweep_dask.png")


# ---- cosim_braking.py -------------------------------------------------------------------------

@pytest.fixture(scope="module")
def braking(tmp_path_factory):
    path = fmu(2)
    d = tmp_path_factory.mktemp("braking")
    run_script("cosim_braking.py", "--fmu", path, "--out", d, "--step-size", 0.01)
    return read_csv(d / "cosim_braking.csv"), d


def test_braking_vehicle_is_physical(braking):
    c, d = braking
    h = 0.01
    assert np.allclose(c["time"], h * np.arange(len(c["time"])))
    assert np.all(np.diff(c["speed_m_s"]) <= 1e-12) and np.all(np.diff(c["distance_m"]) >= 0)
    assert c["speed_m_s"][-1] < 1.0  # ran to (nearly) a standstill
    # The braking force never exceeds the adhesion limit, and a wheel slides only where the demand
    # exceeds it or while it is catching up after a slide (wheel slower than the vehicle).
    assert np.all(c["braking_force_N"] <= c["mu"] * c["wheel_load_N"] * (1 + 1e-12))
    sliding = c["sliding"] > 0
    over = c["demanded_force_N"] > c["mu"] * c["wheel_load_N"]
    assert np.all(~over | sliding)
    assert np.all(over[sliding] | (c["slip_velocity_m_s"][sliding] > 0))
    assert np.all(c["slip_velocity_m_s"][~sliding] == pytest.approx(0.0, abs=1e-9))
    assert np.all(c["braking_force_N"][sliding] == pytest.approx(c["mu"][sliding] * c["wheel_load_N"][sliding]))
    assert sliding.any() and not sliding.all()
    assert_png(d / "cosim_braking.png")


def test_braking_growth_index_grows_only_while_sliding(braking):
    c, _ = braking
    g = c["growth_index"]
    dg = np.diff(np.concatenate([[0.0], g]))
    assert np.all(dg >= 0)
    sliding = c["sliding"] > 0
    assert np.all(dg[~sliding] == 0)
    unstable = c["unstable_count"] > 0
    # Growth is ∫ max(0, max Re λ) dt: it rises by max_growth_rate * h in each unstable step.
    assert np.allclose(dg[unstable], c["max_growth_rate"][unstable] * 0.01, rtol=1e-9)
    assert np.all(dg[~unstable] == 0)
    # No friction coupling without sliding, so no instability either; the default track has a
    # high-adhesion patch where a sliding wheel spins up again, so some steps are unstable.
    assert np.all(sliding[unstable])
    assert unstable.any() and g[-1] > 0


def test_braking_wavelength_is_speed_over_frequency(braking):
    c, _ = braking
    unstable = c["unstable_count"] > 0
    lam, v, f = c["corrugation_wavelength_m"], c["speed_m_s"], c["dominant_frequency_hz"]
    assert np.allclose(lam[unstable], v[unstable] / f[unstable], rtol=1e-9)
    assert np.all(lam[~unstable] == 0)


def test_braking_with_fmi3_and_a_step_limit(tmp_path):
    path = fmu(3)
    steps = 120
    run_script("cosim_braking.py", "--fmu", path, "--out", tmp_path, "--steps", steps,
               "--step-size", 0.02, "--patches", "0:0.05,60:0.6")
    c = read_csv(tmp_path / "cosim_braking.csv")
    assert len(c["time"]) == steps
    # The brake build-up exceeds the contaminated patch's adhesion within a second; the sliding wheel
    # is spun up again at μ = 0.6, and only there is the system unstable.
    sliding, unstable = c["sliding"] > 0, c["unstable_count"] > 0
    assert np.all(sliding[unstable]) and unstable.any()
    assert np.all(c["mu"][unstable] == 0.6)
    assert np.all(c["unstable_count"][sliding & (c["mu"] == 0.05)] == 0)


# ---- compare_optimizers.py --------------------------------------------------------------------

BIN = os.environ.get("WHEELRAIL_BIN") or os.path.join(ROOT, "target", "release", "wheelrail")
METHODS = ["wheelrail", "wheelrail_fmu", "differential_evolution", "nelder_mead"]
# The growth rate responds to every fastener variable of the synthetic model (the damping ratio
# barely does): the optimizers have something to find.
GROWTH_PROBLEM = """
[design]
names = ["K_RL", "C_RL"]
bounds = [[5.0e6, 2.5e8], [5200.0, 2.6e5]]
log = true
initial = [2.5e7, 2.0e4]

[[scenario]]
mu = 0.2
sliding = true

[[scenario]]
mu = 0.3
sliding = true

[objective]
kind = "growth_rate"
"""


@pytest.fixture(scope="module")
def comparisons(tmp_path_factory):
    """compare_optimizers.py with small settings: FMI 2 on a problem file, FMI 3 on the built-in
    problem. {version: (report, output directory, problem text or None)}."""
    if not os.path.exists(BIN):
        pytest.skip(f"{BIN} not built")
    out = {}
    for version in (2, 3):
        if not FMUS[version] or not os.path.exists(FMUS[version]):
            continue
        d = tmp_path_factory.mktemp(f"compare{version}")
        args = ["--fmu", FMUS[version], "--out", d, "--wheelrail", BIN, "--de-popsize", 5,
                "--de-maxiter", 4, "--nm-maxfev", 60, "--samples", 6, "--starts", 2]
        problem = None
        if version == 2:
            problem = GROWTH_PROBLEM
            (d / "problem.toml").write_text(problem)
            args += ["--problem", d / "problem.toml"]
        r = run_script("compare_optimizers.py", *args, timeout=600)
        assert f"FMI {version}.0" in r.stdout
        out[version] = (json.loads((d / "compare_optimizers.json").read_text()), d, problem)
    return out


def fmu_objective(version, problem_text):
    """The comparison's objective on a fresh FMU instance (the script's own definition)."""
    sys.path.insert(0, EXAMPLES)
    import compare_optimizers as co
    from wheelrail_fmpy import WheelRailFMU

    problem = co.Problem(problem_text or co.DEFAULT_PROBLEM)
    fmu_ = WheelRailFMU(FMUS[version], instance_name="check")
    return fmu_, problem, co.Objective(fmu_, problem)


@pytest.mark.parametrize("version", [2, 3])
def test_compare_table_has_every_method_in_json_and_csv(comparisons, version):
    fmu(version)
    report, d, _ = comparisons[version]
    rows = {r["method"]: r for r in report["methods"]}
    assert list(rows) == METHODS
    names = report["problem"]["names"]
    with open(d / "compare_optimizers.csv", newline="") as f:
        table = list(csv.DictReader(f))
    assert [t["method"] for t in table] == METHODS
    for t in table:
        r = rows[t["method"]]
        assert int(t["evaluations"]) == r["evaluations"]
        assert float(t["best_objective"]) == r["best_objective"]
        for name in names:
            assert float(t[name]) == r["parameters"][name]
            lo, hi = report["problem"]["bounds"][names.index(name)]
            assert lo <= r["parameters"][name] <= hi


@pytest.mark.parametrize("version", [2, 3])
def test_every_method_is_no_worse_than_the_start_and_reports_what_the_fmu_gives(comparisons, version):
    fmu(version)
    report, _, problem_text = comparisons[version]
    fmu_, problem, objective = fmu_objective(version, problem_text)
    with fmu_:
        f0 = objective.at_x(problem.initial)
        assert f0 == pytest.approx(report["initial_objective"], rel=1e-12)
        for r in report["methods"]:
            # wheelrail starts from the initial point after the round trip through the unit
            # variables, a last-bit difference in the design values.
            assert r["best_objective"] <= f0 + 1e-12 * abs(f0), r["method"]
            x = [r["parameters"][name] for name in problem.names]
            assert objective.at_x(x) == pytest.approx(r["best_objective"], rel=1e-12), r["method"]
            history = r["history"]
            assert all(b <= a for a, b in zip(history, history[1:])), r["method"]
            # wheelrail's own run reports the reduced model's value, the table the FMU's
            reported = r["details"].get("reduced_model_objective", r["best_objective"])
            assert history[-1] == pytest.approx(reported, rel=1e-12)
            assert reported == pytest.approx(r["best_objective"], rel=1e-9), r["method"]


@pytest.mark.parametrize("version", [2, 3])
def test_wheelrail_needs_fewer_fmu_runs_than_differential_evolution(comparisons, version):
    fmu(version)
    report, _, _ = comparisons[version]
    rows = {r["method"]: r for r in report["methods"]}
    scenarios = len(report["problem"]["scenarios"])
    de = rows["differential_evolution"]
    assert de["evaluations"] == de["details"]["objective_calls"] * scenarios
    assert 0 < rows["wheelrail"]["evaluations"] < de["evaluations"]
    # the global phase: the initial point and 6 sample points, one run per scenario each, then
    # two local runs; the evaluations count them all
    for method in ("wheelrail", "wheelrail_fmu"):
        search = rows[method]["details"]["search"]
        assert search["sample_evaluations"] == 7 * scenarios, method
        assert len(search["starts"]) == 2, method
        runs = sum(s["evaluations"] for s in search["starts"])
        assert rows[method]["evaluations"] == search["sample_evaluations"] + runs, method


def test_comparison_on_the_growth_problem_improves_on_the_start(comparisons):
    if 2 not in comparisons:
        pytest.skip("needs the FMI 2 FMU")
    report, _, _ = comparisons[2]
    f0 = report["initial_objective"]
    for r in report["methods"]:
        assert r["best_objective"] < f0, r["method"]
