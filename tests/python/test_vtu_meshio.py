"""Reads the .vtu mode shapes of `wheelrail modes --vtu` back with meshio: hexahedra, the part
cell field and a 3-component displacement per point; the .pvd lists every file."""
import os
import subprocess
import xml.etree.ElementTree as ET

import meshio
import pytest

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
BIN = os.environ.get("WHEELRAIL_BIN") or os.path.join(ROOT, "target", "release", "wheelrail")


@pytest.fixture(scope="module")
def vtu_dir(tmp_path_factory):
    if not os.path.exists(BIN):
        pytest.skip(f"{BIN} not built")
    out = tmp_path_factory.mktemp("vtu")
    subprocess.run(
        # The CLI checks each --set against the values set so far: shrink the wheel span before
        # the rail.
        [BIN, "modes", "--count", "3", "--vtu", str(out),
         "--set", "band_hi_hz=400", "--set", "basis_hz=800", "--set", "bogie_spacing=2.6",
         "--set", "wheelbase=1.2", "--set", "rail_length=6", "--set", "mesh_refinement=0.25"],
        check=True)
    return out


def test_modes_read_back_with_meshio(vtu_dir):
    files = sorted(f for f in os.listdir(vtu_dir) if f.endswith(".vtu"))
    assert len(files) == 3
    m = meshio.read(os.path.join(vtu_dir, files[0]))
    hexes = m.cells_dict["hexahedron"]
    assert hexes.shape[1] == 8 and hexes.max() < len(m.points)
    assert m.point_data["displacement"].shape == (len(m.points), 3)
    assert abs(m.point_data["displacement"]).max() > 0
    assert len(m.cell_data["part"][0]) == len(hexes)
    sets = ET.parse(os.path.join(vtu_dir, "mode.pvd")).getroot().iter("DataSet")
    steps = [float(s.get("timestep")) for s in sets]
    assert len(steps) == 3 and steps == sorted(steps)


def test_complex_modes_read_back_with_meshio(tmp_path):
    """`wheelrail analyze --vtu`: one file per complex mode in the band with the real and imaginary
    parts of φ as point fields, not both zero, and the .pvd steps at the mode frequencies."""
    if not os.path.exists(BIN):
        pytest.skip(f"{BIN} not built")
    out = tmp_path / "complex"
    report = tmp_path / "analysis.json"
    subprocess.run(
        [BIN, "analyze", "--vtu", str(out), "--json", str(report),
         "--set", "band_hi_hz=400", "--set", "basis_hz=800", "--set", "bogie_spacing=2.6",
         "--set", "wheelbase=1.2", "--set", "rail_length=6", "--set", "mesh_refinement=0.25"],
        check=True, stdout=subprocess.DEVNULL)
    import json
    modes = json.loads(report.read_text())["modes"]
    files = sorted(f for f in os.listdir(out) if f.endswith(".vtu"))
    assert len(files) == len(modes) > 0
    m = meshio.read(os.path.join(out, files[0]))
    re, im = m.point_data["displacement_real"], m.point_data["displacement_imag"]
    assert re.shape == im.shape == (len(m.points), 3)
    assert abs(re).max() + abs(im).max() > 0
    sets = ET.parse(os.path.join(out, "mode.pvd")).getroot().iter("DataSet")
    steps = [float(s.get("timestep")) for s in sets]
    freqs = sorted(md["frequency_hz"] for md in modes)
    assert len(steps) == len(freqs)
    assert all(abs(a - b) <= 1e-6 * b for a, b in zip(sorted(steps), freqs))
