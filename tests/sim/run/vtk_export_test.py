"""`jointsynth export` read back by VTK's own readers (python3-vtk9's vtkXMLPolyDataReader and
vtkPLYReader, what ParaView uses), on a two-cube run whose cubes touch at every step:
  - the zlib-compressed .vtp files (header_type UInt64, vtkZLibDataCompressor) read with the point
    and triangle counts their Piece declares, and the same points, normals, connectivity and contact
    arrays as the same export written with --encoding ascii, parsed here as text (so VTK's zlib
    decoding is checked against numbers that never went through zlib);
  - the points are the PLY export's vertices (another writer, float32), the normals unit and
    outward (each cube's vertices lie outside its centroid along them);
  - the fixed body is one file (fixed.vtp), named by path.pvd at every step;
  - each step's field data is path.csv's row: every number exactly (Float64), stop_reason and
    decision as text, the step and f with their units;
  - the contact patch is on both bodies: the moving cube's point array `contact` is red in its PLY
    and non-zero, the fixed cube's patch (fixed_contact_NNNN.vtp) is its PLY's red vertices;
  - STL and PLY exports print index.csv and write it: one row per step, the files and path.csv's pose.
Skipped without python3-vtk9 (failed under CI=true). Runs the CLI of this build (JOINTSYNTH_EXE)."""
from __future__ import annotations

import csv
import os
import subprocess
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

EXE = os.environ.get("JOINTSYNTH_EXE", "")
SOURCE = Path(os.environ.get("JOINTSYNTH_SOURCE_DIR", Path(__file__).resolve().parents[3]))
IN_CI = os.environ.get("CI", "") not in ("", "false")


def need(condition: bool, why: str) -> None:
    if condition:
        return
    if IN_CI:
        pytest.fail(f"{why} (CI=true: nothing may skip; tools/install_deps.sh installs it)")
    pytest.skip(why)


try:
    from vtkmodules.util.numpy_support import vtk_to_numpy
    from vtkmodules.vtkIOPLY import vtkPLYReader
    from vtkmodules.vtkIOXML import vtkXMLPolyDataReader
    HAVE_VTK = True
except ImportError:
    HAVE_VTK = False


def cli(*args):
    need(bool(EXE), "JOINTSYNTH_EXE is not set")
    r = subprocess.run([EXE, *args], capture_output=True, text=True)
    assert r.returncode == 0, f"jointsynth {' '.join(args)}: {r.stderr}"
    return r


def read(reader_class, path: Path):
    reader = reader_class()
    reader.SetFileName(str(path))
    reader.Update()
    return reader.GetOutput()


def ascii_arrays(path: Path) -> dict:
    """The --encoding ascii file's arrays by (section, name), as float32 or float64 per their type."""
    root = ET.parse(path).getroot()
    piece = root.find("PolyData/Piece")
    out = {}
    for section in ("PointData", "CellData", "Points", "Polys"):
        element = piece.find(section)
        if element is None:
            continue
        for a in element.findall("DataArray"):
            dtype = {"Float32": np.float32, "Float64": np.float64}.get(a.get("type"), np.int64)
            out[(section, a.get("Name"))] = np.array(a.text.split(), dtype=dtype)
    return out


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    need(HAVE_VTK, "python3-vtk9 is not installed")
    d = tmp_path_factory.mktemp("vtk_export")
    cli("simulate", str(SOURCE / "scenes" / "two_cubes.toml"), "--out", str(d / "run"), "--quiet", "--no-report")
    printed = {}
    for name, args in {"vtp": [], "ascii": ["--encoding", "ascii"], "ply": ["--format", "ply"],
                       "stl": ["--format", "stl"]}.items():
        printed[name] = cli("export", str(d / "run"), "--out", str(d / name), *args)
    with open(d / "run" / "path.csv") as f:
        path = list(csv.DictReader(f))
    return d, path, printed


def frames(d: Path) -> int:
    return len(list((d / "vtp").glob("moving_*.vtp")))


def test_vtk_reads_the_compressed_files_with_their_counts_and_values(exported):
    d, path, _ = exported
    n = frames(d)
    assert n == len(path) == 5
    names = ["fixed.vtp"] + [f"{p}_{k:04d}.vtp" for k in range(n) for p in ("moving", "fixed_contact")]
    for name in names:
        text = (d / "vtp" / name).read_bytes()
        head = text[: text.find(b"<PolyData>")].decode()
        assert 'header_type="UInt64"' in head and 'compressor="vtkZLibDataCompressor"' in head, name
        poly = read(vtkXMLPolyDataReader, d / "vtp" / name)
        piece = ET.parse(d / "ascii" / name).getroot().find("PolyData/Piece")
        assert poly.GetNumberOfPoints() == int(piece.get("NumberOfPoints")), name
        assert poly.GetNumberOfPolys() == int(piece.get("NumberOfPolys")), name
        reference = ascii_arrays(d / "ascii" / name)
        if poly.GetNumberOfPoints() == 0:
            continue
        points = vtk_to_numpy(poly.GetPoints().GetData())
        assert points.dtype == np.float32
        assert np.array_equal(points.ravel(), reference[("Points", "Points")]), name
        cells = vtk_to_numpy(poly.GetPolys().GetConnectivityArray())
        assert np.array_equal(cells, reference[("Polys", "connectivity")]), name
        for section, data in (("PointData", poly.GetPointData()), ("CellData", poly.GetCellData())):
            for (s, array), values in reference.items():
                if s == section:
                    assert np.array_equal(vtk_to_numpy(data.GetArray(array)).ravel(), values), (name, s, array)
        normals = vtk_to_numpy(poly.GetPointData().GetNormals())
        assert np.allclose(np.linalg.norm(normals, axis=1), 1, atol=1e-6), name
        if not name.startswith("fixed_contact"):  # a closed cube: its normals point away from its centre
            assert np.all(np.einsum("ij,ij->i", normals, points - points.mean(axis=0)) > 0), name


def test_the_fixed_body_is_written_once_and_named_at_every_step(exported):
    d, path, printed = exported
    assert printed["vtp"].stdout == f"{d / 'vtp' / 'path.pvd'}\n"
    assert sorted(p.name for p in (d / "vtp").glob("fixed*.vtp") if "contact" not in p.name) == ["fixed.vtp"]
    sets = ET.parse(d / "vtp" / "path.pvd").getroot().findall("Collection/DataSet")
    by_part = {}
    for s in sets:
        by_part.setdefault(s.get("part"), []).append(s)
    assert [s.get("file") for s in by_part["0"]] == ["fixed.vtp"] * len(path)
    assert [s.get("file") for s in by_part["1"]] == [f"moving_{k:04d}.vtp" for k in range(len(path))]
    assert [s.get("file") for s in by_part["2"]] == [f"fixed_contact_{k:04d}.vtp" for k in range(len(path))]
    assert [s.get("timestep") for s in by_part["1"]] == [row["step"] for row in path]


def test_each_step_carries_its_path_csv_row(exported):
    d, path, _ = exported
    for k, row in enumerate(path):
        for name in (f"moving_{k:04d}.vtp", f"fixed_contact_{k:04d}.vtp"):
            fd = read(vtkXMLPolyDataReader, d / "vtp" / name).GetFieldData()
            assert fd.GetArray("frame").GetValue(0) == k
            for column, text in row.items():
                if text == "":
                    assert fd.GetAbstractArray(column) is None, (name, column)
                    continue
                field = {"step": "step_x_mm", "f": "f_mm"}.get(column, column)
                array = fd.GetAbstractArray(field)
                assert array is not None, (name, field)
                if column in ("stop_reason", "decision"):
                    assert array.GetValue(0) == text
                elif column in ("iterations", "evaluations"):
                    assert array.GetValue(0) == int(text)
                else:
                    assert array.GetDataTypeAsString() == "double" and array.GetValue(0) == float(text), field
            assert fd.GetAbstractArray("body").GetValue(0) == ("upper" if name.startswith("moving") else "lower")


def test_the_contact_patch_is_on_both_bodies(exported):
    d, path, _ = exported
    red = np.array([230, 38, 26])
    fixed_points = vtk_to_numpy(read(vtkXMLPolyDataReader, d / "vtp" / "fixed.vtp").GetPoints().GetData())
    for k in range(len(path)):
        moving = read(vtkXMLPolyDataReader, d / "vtp" / f"moving_{k:04d}.vtp")
        contact = vtk_to_numpy(moving.GetPointData().GetArray("contact"))
        assert contact.sum() > 0, f"step {k}: no patch on the moving cube"
        # The penetration as VTK reads it: one float per point, ≥ 0, some point inside the other cube.
        depth = moving.GetPointData().GetArray("penetration_mm")
        assert depth is not None and depth.GetDataTypeAsString() == "float", f"step {k}"
        depth = vtk_to_numpy(depth)
        assert depth.shape == (moving.GetNumberOfPoints(),) and depth.min() >= 0 and depth.max() > 0, f"step {k}"
        ply = read(vtkPLYReader, d / "ply" / f"moving_{k:04d}.ply")
        assert np.allclose(vtk_to_numpy(ply.GetPoints().GetData()), vtk_to_numpy(moving.GetPoints().GetData()))
        assert np.array_equal(np.all(vtk_to_numpy(ply.GetPointData().GetArray("RGB")) == red, axis=1), contact == 1)
        patch = read(vtkXMLPolyDataReader, d / "vtp" / f"fixed_contact_{k:04d}.vtp")
        assert patch.GetNumberOfPolys() > 0, f"step {k}: no patch on the fixed cube"
        fixed_ply = read(vtkPLYReader, d / "ply" / f"fixed_{k:04d}.ply")
        ply_points = vtk_to_numpy(fixed_ply.GetPoints().GetData())
        assert np.array_equal(ply_points, fixed_points), "fixed.vtp is the fixed body of every step"
        marked = ply_points[np.all(vtk_to_numpy(fixed_ply.GetPointData().GetArray("RGB")) == red, axis=1)]
        patch_points = vtk_to_numpy(patch.GetPoints().GetData())
        assert {tuple(p) for p in marked} == {tuple(p) for p in patch_points}, f"step {k}"


def test_stl_and_ply_print_and_write_an_index(exported):
    d, path, printed = exported
    for fmt in ("stl", "ply"):
        index = d / fmt / "index.csv"
        assert printed[fmt].stdout == f"{index}\n"
        # STL: fixed.stl once (it has no per-vertex data to change); PLY: both bodies every frame.
        files = len(path) + 2 if fmt == "stl" else 2 * len(path) + 1
        assert f"{files} files for {len(path)} steps in {d / fmt}" in printed[fmt].stderr
        with open(index) as f:
            rows = list(csv.DictReader(f))
        assert len(rows) == len(path)
        for k, (row, step) in enumerate(zip(rows, path)):
            assert row["frame"] == str(k) and row["step"] == step["step"]
            fixed_file = "fixed.stl" if fmt == "stl" else f"fixed_{k:04d}.{fmt}"
            assert row["fixed_file"] == fixed_file and row["moving_file"] == f"moving_{k:04d}.{fmt}"
            assert (d / fmt / row["fixed_file"]).is_file() and (d / fmt / row["moving_file"]).is_file()
            for column in ("x_mm", "y_mm", "z_mm", "roll_deg", "pitch_deg", "yaw_deg", "dorsi_plantar_deg",
                           "superior_inferior_mm"):
                assert row[column] == step[column], column
