#!/usr/bin/env bash
# FMU tests with FMPy (PyPI): creates tests/python/.venv, installs fmpy, pytest, meshio and what the
# scripted studies in examples/ need (matplotlib, dask distributed), builds both FMUs from the
# synthetic reduced model (release profile) and runs the pytest suite on them. Honours
# CARGO_TARGET_DIR.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
venv="$here/.venv"
target="${CARGO_TARGET_DIR:-$root/target}"
case "$target" in /*) ;; *) target="$root/$target" ;; esac
if [ ! -x "$venv/bin/python" ]; then
    python3 -m venv "$venv"
fi
"$venv/bin/python" -m pip install --quiet --disable-pip-version-check \
    fmpy pytest meshio scipy matplotlib "dask[distributed]"
(cd "$root" && cargo build --release -p wheelrail-fmu --lib --example synthetic_fmus && cargo build --release -p wheelrail --bin wheelrail)
out="$root/target/fmu-python"
"$target/release/examples/synthetic_fmus" "$out"
export WHEELRAIL_FMU2="$out/WheelRail-fmi2.fmu" WHEELRAIL_FMU3="$out/WheelRail-fmi3.fmu"
export WHEELRAIL_BIN="$target/release/wheelrail"
for f in "$WHEELRAIL_FMU2" "$WHEELRAIL_FMU3"; do
    "$venv/bin/fmpy" validate "$f"
done
"$venv/bin/python" -m pytest -q "$here" "$@"
