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
# FMUs of the finite-element model: the short track, sliding across the rail (unstable at μ = 0.8),
# with the reduced model's own sweep and the full analysis at μ = 0.8 as references.
real="$out/short_track"
mkdir -p "$real"
track=(--model "$root/examples/short_track.toml" --set sliding_angle_deg=90)
"$WHEELRAIL_BIN" reduce "${track[@]}" --out "$real/reduced.wrm"
"$WHEELRAIL_BIN" fmu --fmi 2 --reduced "$real/reduced.wrm" --out "$real/WheelRail-fmi2.fmu"
"$WHEELRAIL_BIN" fmu --fmi 3 --reduced "$real/reduced.wrm" --out "$real/WheelRail-fmi3.fmu"
"$WHEELRAIL_BIN" sweep --reduced "$real/reduced.wrm" --param mu --from 0.4 --to 0.8 --steps 2 \
    --csv "$real/sweep.csv"
"$WHEELRAIL_BIN" analyze "${track[@]}" --set mu=0.8 --json "$real/analysis.json" >/dev/null
export WHEELRAIL_REAL_FMU2="$real/WheelRail-fmi2.fmu" WHEELRAIL_REAL_FMU3="$real/WheelRail-fmi3.fmu"
export WHEELRAIL_REAL_SWEEP="$real/sweep.csv" WHEELRAIL_REAL_ANALYSIS="$real/analysis.json"
for f in "$WHEELRAIL_FMU2" "$WHEELRAIL_FMU3"; do
    "$venv/bin/fmpy" validate "$f"
done
"$venv/bin/python" -m pytest -q "$here" "$@"
