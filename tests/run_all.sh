#!/usr/bin/env bash
# Runs every test of the workspace: the Rust unit and integration tests, the release-mode
# slow suites (paper-scale model, convergence), and the Python tests through fmpy in a
# virtual environment created here (.venv). Usage: tests/run_all.sh [--quick]
set -euo pipefail
cd "$(dirname "$0")/.."
quick=${1:-}

echo "== cargo fmt / clippy"
cargo fmt --all -- --check
cargo clippy --workspace --all-targets -- -D warnings

echo "== Rust tests (debug)"
# The FMU tests package the cdylib, which `cargo test` does not build by itself.
cargo build -p wheelrail-fmu --lib
cargo test --workspace

if [ "$quick" != "--quick" ]; then
  echo "== slow suites (release)"
  # The CalculiX cross-check (solver/tests/export_calculix.rs) needs ccx.
  if ! command -v ccx >/dev/null 2>&1; then
    apt-get update && apt-get install -y calculix-ccx
  fi
  # The benchmarks (slender_lattice…, default_model_modes…, default_model_contact_updates)
  # print tables and are run by name; see the README's performance section.
  cargo test --release --workspace -- --ignored --test-threads=1 \
    --skip slender_lattice_100k_dof_500_modes --skip default_model_modes_below_2400_hz \
    --skip default_model_contact_updates
fi

if [ -x tests/python/run.sh ]; then
  echo "== Python tests (fmpy)"
  tests/python/run.sh
fi
echo "== all tests passed"
