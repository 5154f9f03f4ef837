"""`jointsynth export RUN --format opensim` (sim/run/opensim_export.h) checked by an independent reader
(opensim_check.py: OpenSim 4's element structure, SimmSpline as Forsythe-Malcolm-Moler define it, the
SpatialTransform's rotation order and axes, the joint tree):
  - the model's structure is OpenSim 4's (and the checker rejects broken variants of it);
  - the moving body's pose in ground, evaluated from the model at each step's coordinate value,
    reproduces transforms.csv within 1e-6 mm and 1e-6 rad, for a rotation step (a screw-joint
    phantom stepped in roll: every DOF coupled) and a translation step (two_cubes: metres);
  - between steps the model composes its axes exactly as jointsynth composes a pose, and the
    motion is smooth: no spline swings beyond three times its neighbouring chords' slope, and
    every spline is C1 and C2 at the knots;
  - the reader's spline is OpenSim's: it reproduces cubics exactly (FMM's end conditions), a
    parabola through three knots and a line through two, and extrapolates linearly;
  - the motion file holds the coordinate over the feasible steps; the masses are the voxels' at the
    stated density; the coordinate is named anatomically.
Runs the CLI of this build (JOINTSYNTH_EXE)."""
from __future__ import annotations

import copy
import json
import math
import os
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))
import opensim_check as oc  # noqa: E402

EXE = os.environ.get("JOINTSYNTH_EXE", "")
SOURCE = Path(os.environ.get("JOINTSYNTH_SOURCE_DIR", Path(__file__).resolve().parents[3]))


def cli(*args):
    if not EXE:
        if os.environ.get("CI", "") not in ("", "false"):
            pytest.fail("JOINTSYNTH_EXE is not set (CI=true: nothing may skip)")
        pytest.skip("JOINTSYNTH_EXE is not set")
    r = subprocess.run([EXE, *args], capture_output=True, text=True)
    assert r.returncode == 0, f"jointsynth {' '.join(args)}: {r.stderr}"
    return r


def read_csv(file: Path) -> tuple[list[str], list[list[str]]]:
    lines = file.read_text().splitlines()
    return lines[0].split(","), [line.split(",") for line in lines[1:]]


def canonical(e: ET.Element) -> tuple:
    """An element's tag, attributes, stripped text and children, without layout whitespace."""
    return (e.tag, sorted(e.attrib.items()), (e.text or "").strip(), [canonical(c) for c in e])


def transforms(run: Path) -> list[tuple[float, np.ndarray]]:
    header, rows = read_csv(run / "transforms.csv")
    out = []
    for row in rows:
        v = dict(zip(header, row))
        out.append((float(v["step"]), np.array([[float(v[f"m{r}{c}"]) for c in range(4)] for r in range(4)])))
    return out


@pytest.fixture(scope="module")
def phantom_run(tmp_path_factory) -> Path:
    """A barrel phantom (42° / 16°) at 1 mm, stepped in roll -10 ... 10° by 2.5 (the robust method)."""
    d = tmp_path_factory.mktemp("phantom")
    cli("phantom-joint", "--kind", "barrel", "--inclination-deg", "42", "--deviation-deg", "16", "--voxel-mm", "1",
        "--out", str(d / "phantom"))
    cli("simulate", str(d / "phantom" / "scene.toml"), "--out", str(d / "run"), "--no-report", "--quiet",
        "--threads", "2")
    cli("export", str(d / "run"), "--format", "opensim", "--out", str(d / "osim"))
    return d


@pytest.fixture(scope="module")
def cubes_run(tmp_path_factory) -> Path:
    d = tmp_path_factory.mktemp("cubes")
    cli("simulate", str(SOURCE / "scenes" / "two_cubes.toml"), "--out", str(d / "run"), "--no-report", "--quiet")
    cli("export", str(d / "run"), "--format", "opensim")  # default folder: RUN/opensim
    return d


def round_trip(run: Path, model_file: Path, rotational: bool) -> oc.Model:
    model = oc.Model(ET.parse(model_file).getroot())
    moving = next(b for b, j in model.joints.items() if j.kind == "CustomJoint")
    steps = transforms(run)
    assert len(steps) >= 2
    for step, X_csv in steps:
        q = math.radians(step) if rotational else step / 1000
        X = model.body_in_ground(moving, q)
        angle = oc.rotation_angle(X[:3, :3].T @ X_csv[:3, :3])
        distance_mm = np.linalg.norm(X[:3, 3] * 1000 - X_csv[:3, 3])
        assert angle <= 1e-6, (step, angle)
        assert distance_mm <= 1e-6, (step, distance_mm)
    return model


def test_phantom_round_trips_transforms_csv(phantom_run):
    model = round_trip(phantom_run / "run", phantom_run / "osim" / "model.osim", rotational=True)
    joint = next(j for j in model.joints.values() if j.kind == "CustomJoint")
    # A roll step about the vertical, which the phantom's [anatomy] calls superior.
    assert joint.coordinate == "subtalar_internal_external"
    # Every axis but roll's is a spline of the coordinate (all five coupled), roll's the identity.
    kinds = [type(f).__name__ for _, f, _ in joint.axes]
    assert kinds.count("Spline") == 5, kinds


def pose_motion(c_m: np.ndarray, R_WN: np.ndarray, roll, pitch, yaw, x, y, z) -> np.ndarray:
    """jointsynth's pose as a world motion (sim/scene/pose.h), metres: T(c) R_WN [R | t] R_WN^T T(-c),
    R = R_y(roll) R_z(yaw) R_x(pitch)."""
    ex, ey, ez = np.eye(3)
    R = oc.rotation(ey, roll) @ oc.rotation(ez, yaw) @ oc.rotation(ex, pitch)
    inner = oc.homogeneous(R, np.array([x, y, z]))
    frame = oc.homogeneous(R_WN, np.zeros(3))
    return oc.homogeneous(np.eye(3), c_m) @ frame @ inner @ frame.T @ oc.homogeneous(np.eye(3), -c_m)


def test_between_steps_the_motion_is_smooth(phantom_run):
    model = oc.Model(ET.parse(phantom_run / "osim" / "model.osim").getroot())
    moving = next(b for b, j in model.joints.items() if j.kind == "CustomJoint")
    joint = model.joints[moving]
    c_m = joint.X_parent_P[:3, 3]
    R_WN = joint.X_parent_P[:3, :3]
    steps = [math.radians(s) for s, _ in transforms(phantom_run / "run")]
    dense = [q0 + t * (q1 - q0) for q0, q1 in zip(steps, steps[1:]) for t in np.linspace(0, 1, 11)[:-1]] + steps[-1:]
    for q in dense:
        # Between the steps too, the model composes its axes as jointsynth composes a pose:
        # rotation1..3 = roll, yaw, pitch and translation1..3 = x, y, z of the same q.
        roll, yaw, pitch, x, y, z = (f(q) for _, f, _ in joint.axes)
        X = model.body_in_ground(moving, q)
        assert np.all(np.isfinite(X))
        expected = pose_motion(c_m, R_WN, roll, pitch, yaw, x, y, z)
        assert oc.rotation_angle(X[:3, :3].T @ expected[:3, :3]) <= 1e-12
        assert np.linalg.norm(X[:3, 3] - expected[:3, 3]) <= 1e-12
    for _, f, uses in joint.axes:
        if not isinstance(f, oc.Spline):
            continue
        # No jump or wild swing between the steps: on every interval the spline's slope stays within
        # three times the steepest chord within two intervals of it (a cubic spline's slope at a
        # point is set by the knots around it, decaying by about 3.7 a knot), and its values within
        # the knots' range widened by half of it.
        chords = np.abs(np.diff(f.y) / np.diff(f.x))
        lo, hi = f.y.min(), f.y.max()
        for k in range(len(f.x) - 1):
            near = chords[max(0, k - 2):k + 3].max()
            t = np.linspace(f.x[k], f.x[k + 1], 21)
            values = np.array([f(v) for v in t])
            slopes = np.abs(np.diff(values) / np.diff(t))
            assert slopes.max() <= 3 * near + 1e-12, (k, slopes.max(), near)
            assert values.min() >= lo - (hi - lo) / 2 and values.max() <= hi + (hi - lo) / 2
        for k in range(1, len(f.x) - 1):  # C1 and C2 at the interior knots
            left, right = f._piece(f.x[k], k - 1, 1), f._piece(f.x[k], k, 1)
            assert abs(left - right) <= 1e-9 * max(1.0, abs(left))
            assert abs(f._piece(f.x[k], k - 1, 2) - f._piece(f.x[k], k, 2)) <= 1e-9 * max(1.0, abs(f.M[k]))


def test_translation_step_in_metres_and_constants(cubes_run):
    model = round_trip(cubes_run / "run", cubes_run / "run" / "opensim" / "model.osim", rotational=False)
    joint = next(j for j in model.joints.values() if j.kind == "CustomJoint")
    # two_cubes steps horizontal = +x, and its default [anatomy] has medial = -x.
    assert joint.coordinate == "subtalar_medial_lateral"
    # An axis whose value is the same at every feasible step is a Constant of no coordinate, any
    # other a spline of the coordinate; the stepped axis (x) is the coordinate itself.
    header, rows = read_csv(cubes_run / "run" / "path.csv")
    rows = [dict(zip(header, r)) for r in rows if dict(zip(header, r))["stop_reason"] != "infeasible"]
    for (_, f, uses), column in zip(joint.axes, ["roll_deg", "yaw_deg", "pitch_deg", "x_mm", "y_mm", "z_mm"]):
        if column == "x_mm":
            assert uses and not isinstance(f, oc.Spline) and f(0.25) == pytest.approx(0.25, abs=1e-15)
            continue
        constant = len({r[column] for r in rows}) == 1
        assert isinstance(f, oc.Spline) == (not constant) and uses == (not constant), column


def test_structure_is_opensim_4_and_the_checker_can_fail(phantom_run):
    root = ET.parse(phantom_run / "osim" / "model.osim").getroot()
    oc.check_structure(root)
    fragment = ET.parse(phantom_run / "osim" / "custom_joint.xml").getroot()
    assert fragment.tag == "CustomJoint"
    model_joint = root.find("Model/JointSet/objects/CustomJoint")
    assert canonical(fragment) == canonical(model_joint)  # the fragment is the model's joint

    def broken(edit):
        r = copy.deepcopy(root)
        edit(r)
        with pytest.raises(oc.ModelError):
            oc.check_structure(r)

    st = "Model/JointSet/objects/CustomJoint/SpatialTransform"
    broken(lambda r: r.find(st).remove(r.find(st)[5]))                              # five axes
    broken(lambda r: r.find(st).insert(0, r.find(st)[3]))                            # out of order
    broken(lambda r: setattr(r.find(st + "/TransformAxis/SimmSpline/x"), "text", "1 0 2"))
    broken(lambda r: setattr(r.find("Model/JointSet/objects/CustomJoint/socket_parent_frame"), "text", "nowhere"))
    broken(lambda r: r.set("Version", "30000"))
    broken(lambda r: r.find("Model/BodySet/objects/Body").remove(r.find("Model/BodySet/objects/Body/mass")))
    broken(lambda r: r.find("Model/JointSet/objects").remove(r.find("Model/JointSet/objects/WeldJoint")))
    broken(lambda r: r.find("Model").append(ET.Element("NotAnOpenSimElement")))
    broken(lambda r: setattr(r.find(st + "/TransformAxis/coordinates"), "text", "someone_else"))


def test_reader_spline_is_fmm():
    rng = np.random.default_rng(7)
    x = np.sort(rng.uniform(-1, 2, 7))
    x = np.unique(np.round(x, 3))
    cubic = lambda t: 0.3 * t ** 3 - 1.1 * t ** 2 + 0.5 * t - 2  # FMM's end conditions reproduce cubics
    s = oc.Spline(x, cubic(x))
    for t in np.linspace(x[0], x[-1], 57):
        assert abs(s(t) - cubic(t)) <= 1e-11
    parabola = lambda t: 2 * t * t - t + 1
    p = oc.Spline(np.array([0.0, 0.4, 1.0]), parabola(np.array([0.0, 0.4, 1.0])))
    for t in np.linspace(0, 1, 13):
        assert abs(p(t) - parabola(t)) <= 1e-12
    line = oc.Spline(np.array([1.0, 3.0]), np.array([2.0, 6.0]))
    assert line(2.5) == pytest.approx(5.0, abs=1e-15)
    # Outside the knots: the end slope, linearly.
    assert s(x[-1] + 0.5) == pytest.approx(cubic(x[-1]) + 0.5 * s(x[-1], 1), abs=1e-11)
    assert s(x[0] - 0.25) == pytest.approx(cubic(x[0]) - 0.25 * s(x[0], 1), abs=1e-11)


def test_motion_file_and_masses(phantom_run):
    header, columns, data = oc.read_mot((phantom_run / "osim" / "motion.mot").read_text())
    assert header["inDegrees"] == "yes"
    assert columns == ["time", "subtalar_internal_external"]
    steps = [s for s, _ in transforms(phantom_run / "run")]
    assert list(data[:, 1]) == steps  # degrees, as path.csv writes the steps
    root = ET.parse(phantom_run / "osim" / "model.osim").getroot()
    truth = json.loads((phantom_run / "phantom" / "truth.json").read_text())
    masses = [float(b.find("mass").text) for b in root.find("Model/BodySet/objects")]
    assert len(masses) == 2
    # The phantom's voxel counts (the label map's), at 1 mm and the default 1400 kg/m³.
    counts = [truth["labels"]["static_voxels"], truth["labels"]["moving_voxels"]]
    assert masses == pytest.approx([c * 1e-9 * 1400 for c in counts], rel=1e-12)
    # The meshes the bodies attach are there, in mm scaled to metres.
    for mesh in root.iter("Mesh"):
        assert (phantom_run / "osim" / mesh.find("mesh_file").text).stat().st_size > 84
        assert mesh.find("scale_factors").text == "0.001 0.001 0.001"
