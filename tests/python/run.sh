#!/usr/bin/env bash
# FMU tests with FMPy (PyPI): creates tests/python/.venv, installs fmpy and pytest, builds both
# FMUs from the synthetic reduced model (release profile) and runs the pytest suite on them.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
venv="$here/.venv"
if [ ! -x "$venv/bin/python" ]; then
    python3 -m venv "$venv"
fi
"$venv/bin/python" -m pip install --quiet fmpy pytest meshio
(cd "$root" && cargo build --release -p wheelrail-fmu --lib --example synthetic_fmus && cargo build --release -p wheelrail --bin wheelrail)
out="$root/target/fmu-python"
"$root/target/release/examples/synthetic_fmus" "$out"
export WHEELRAIL_FMU2="$out/WheelRail-fmi2.fmu" WHEELRAIL_FMU3="$out/WheelRail-fmi3.fmu"
# FMUs of the finite-element model itself (the short-track example, reduced model built from a
# full analysis), and the reduced model's own answer at mu = 0.4 to compare the FMU with.
(cd "$root" && cargo build --release -p wheelrail -p wheelrail-fmu)
wr="$root/target/release/wheelrail"
"$wr" reduce --model "$root/examples/short_track.toml" --out "$out/short.wrm"
"$wr" fmu --fmi 2 --model "$root/examples/short_track.toml" --reduced "$out/short.wrm" --out "$out/short-fmi2.fmu"
"$wr" fmu --fmi 3 --model "$root/examples/short_track.toml" --reduced "$out/short.wrm" --out "$out/short-fmi3.fmu"
"$wr" sweep --model "$root/examples/short_track.toml" --reduced "$out/short.wrm" --param mu --from 0.4 --to 0.8 --steps 2 --csv "$out/short-mu.csv"
export WHEELRAIL_REAL_FMU2="$out/short-fmi2.fmu" WHEELRAIL_REAL_FMU3="$out/short-fmi3.fmu" WHEELRAIL_REAL_SWEEP="$out/short-mu.csv"
for f in "$WHEELRAIL_FMU2" "$WHEELRAIL_FMU3" "$WHEELRAIL_REAL_FMU2" "$WHEELRAIL_REAL_FMU3"; do
    "$venv/bin/fmpy" validate "$f"
done
"$venv/bin/python" -m pytest -q "$here" "$@"
