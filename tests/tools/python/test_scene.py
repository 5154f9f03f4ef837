"""jointsynth.Scene: loading (and its errors, as the CLI's one-line messages with file, line and
field), the resolved scene, its frames, contact() against the worked example of
docs/method.md#volume-constraint, contact()
equal to `jointsynth contact --json` bit for bit, from_bones() equal to `jointsynth joint-scene`,
and write_surfaces()."""
import io
import json
import os
from pathlib import Path

import numpy as np
import pytest

import jointsynth as js
from conftest import SCENES, cli


def test_load_properties_and_print(two_cubes):
    scene = js.Scene.load(two_cubes)
    assert scene.file == two_cubes
    assert scene.method == "thesis"
    assert scene.step == "horizontal" and scene.step_unit == "mm"
    assert scene.step_values.dtype == np.float64
    assert list(scene.step_values) == [0.0, 0.25, 0.5, 0.75, 1.0]
    assert (scene.fixed_name, scene.moving_name, scene.voxel_mm) == ("lower", "upper", 1.0)
    assert scene.origin_mm.shape == (3,) and scene.R_WN.shape == (3, 3)
    assert np.allclose(scene.R_WN, np.eye(3))  # the default motion frame is the world frame
    assert set(scene.anatomy) == {"superior", "anterior", "medial"}
    assert np.array_equal(scene.anatomy["superior"], [0, 1, 0])
    out = io.StringIO()
    scene.print(file=out)
    assert out.getvalue() == scene.toml
    # `scene --print` is the same TOML, then the resolved method as comments only.
    printed = cli("scene", str(two_cubes), "--print").stdout
    assert printed.startswith(out.getvalue())
    block = printed[len(out.getvalue()):].splitlines()
    assert all(line == "" or line.startswith("#") for line in block)
    assert "#   step_search = \"warm_started_fletcher_reeves\"" in block  # method = "thesis"
    assert "two_cubes.toml" in repr(scene)
    assert js.Scene.load(two_cubes, method="robust").method == "robust"


def test_load_errors_carry_file_line_and_field(tmp_path):
    bad = tmp_path / "bad.toml"
    text = (SCENES / "two_cubes.toml").read_text()
    line = text[:text.index("voxel_mm = 1.0")].count("\n") + 1
    bad.write_text(text.replace("voxel_mm = 1.0", "voxel_mm = -1.0", 1))
    with pytest.raises(js.Error) as e:
        js.Scene.load(bad)
    err = e.value
    assert isinstance(err, ValueError)
    assert err.file == str(bad) and err.line == line and err.field == "body[0].voxel_mm"
    assert err.message == "expected a number > 0, got -1.0"
    # The same line as the CLI's, after its "jointsynth scene: " prefix.
    r = cli("scene", str(bad), "--print", check=False)
    assert r.returncode == 1 and r.stderr.strip() == f"jointsynth scene: {err}"
    with pytest.raises(js.Error) as e:
        js.Scene.load(tmp_path / "none.toml")
    assert e.value.file == str(tmp_path / "none.toml")
    with pytest.raises(js.Error) as e:
        js.Scene.load(SCENES / "two_cubes.toml", method="fast")
    assert e.value.field == "method"


def test_contact_is_design_section_6(two_cubes):
    scene = js.Scene.load(two_cubes)
    c = scene.contact([0, 3, 0, 0, 0, 0])
    assert c["feasible"] is True and c["reason"] is None and c["fixed_y"] is False
    accuracy = 1e-4  # the scene's accuracy_mm
    assert abs(c["y_contact_mm"] - 1.5) <= accuracy
    assert abs(c["y_noncontact_mm"] - 2.0) <= accuracy
    assert abs(c["D_mm"] - 0.5) <= 2 * accuracy
    assert abs(c["area_mm2"] - 1.0) <= 1e-9
    assert abs(c["f"] - 2.0) <= 0.01
    assert c["y_mm"] == c["y_contact_mm"] and c["pose"][1] == c["y_mm"]
    assert isinstance(c["overlap_evaluations"], int) and c["overlap_evaluations"] > 2
    assert c["pose"].dtype == np.float64 and c["pose"].shape == (6,)
    # Thesis Table 2: at the fixed y = 1.75 the overlap is 1.124433 mm³; no V0 search, no D or f.
    fixed = scene.contact(np.array([0, 1.75, 0, 0, 0, 0]), fixed_y=True)
    assert abs(fixed["volume_mm3"] - 1.124433) <= 1e-6
    assert "D_mm" not in fixed and "f" not in fixed


def test_contact_equals_the_cli_bit_for_bit(two_cubes):
    scene = js.Scene.load(two_cubes)
    for pose in ([0, 3, 0, 0, 0, 0], [0.3, 3, 0.1, 2, -1, 4], [30, 3, 0, 0, 0, 0]):
        mine = scene.contact(pose)
        r = cli("contact", str(two_cubes), "--pose", ",".join(repr(float(v)) for v in pose), "--json", check=False)
        assert r.returncode in (0, 3)
        theirs = json.loads(r.stdout)
        assert theirs["feasible"] == mine["feasible"]
        assert list(theirs["pose"]) == list(mine["pose"])
        for key, value in theirs.items():
            if key in ("scene", "pose"):
                continue
            assert mine[key] == value, key  # every number exactly, None for JSON null
        assert set(mine) - set(theirs) <= {"reason"}


def test_an_infeasible_pose_is_a_result_with_its_reason(two_cubes):
    c = js.Scene.load(two_cubes).contact([30, 3, 0, 0, 0, 0])  # 30 mm aside: the press meets nothing
    assert c["feasible"] is False
    assert isinstance(c["reason"], str) and c["reason"]
    assert c["f"] is None and c["D_mm"] is None and c["volume_mm3"] is None  # never NaN


def test_pose_errors(two_cubes):
    scene = js.Scene.load(two_cubes)
    with pytest.raises(js.Error) as e:
        scene.contact([0, 3, 0])
    assert e.value.field == "pose" and "got 3" in e.value.message
    with pytest.raises(js.Error) as e:
        scene.contact([0, float("nan"), 0, 0, 0, 0])
    assert e.value.field == "pose" and "vertical" in e.value.message
    default = scene.contact()  # the first step from the scene's initial pose, as the CLI without --pose
    assert default["feasible"] is True


def test_from_bones_equals_joint_scene_and_write_surfaces(tmp_path):
    # Two bones as STL: the surfaces of the bundled ellipsoid-in-a-track scene at its scanned pose.
    source = js.Scene.load(SCENES / "ellipsoid_in_track.toml")
    fixed, moving = source.write_surfaces(tmp_path / "bones")
    assert fixed.name == f"{source.fixed_name}.stl" and moving.name == f"{source.moving_name}.stl"
    assert fixed.stat().st_size > 84 and moving.stat().st_size > 84
    args = dict(side="right", superior=(0, 1, 0), step="yaw", from_=-2, to=2, by=2, voxel_mm=1.0)
    out = tmp_path / "mine.toml"
    scene = js.Scene.from_bones(fixed, moving, out=out, **args)
    r = cli("joint-scene", "--fixed", str(fixed), "--moving", str(moving), "--side", "right", "--superior", "0,1,0",
            "--step", "yaw", "--from", "-2", "--to", "2", "--by", "2", "--voxel-mm", "1", "--out",
            str(tmp_path / "mine_cli.toml"))
    assert r.returncode == 0
    # The same scene text but for the output's name in the recorded command line.
    assert out.read_text().replace("mine.toml", "X") == (tmp_path / "mine_cli.toml").read_text().replace(
        "mine_cli.toml", "X")
    assert scene.toml == js.Scene.load(out).toml
    assert list(scene.step_values) == [-2.0, 0.0, 2.0] and scene.step == "yaw"
    with pytest.raises(js.Error) as e:
        js.Scene.from_bones(fixed, moving, out=out, **args)  # exists, no force
    assert e.value.field == "out"
    with pytest.raises(js.Error) as e:
        js.Scene.from_bones(fixed, moving, side="middle")
    assert e.value.field == "side"
    with pytest.raises(js.Error) as e:
        js.Scene.from_bones(tmp_path / "no.stl", moving, side="left")
    assert "no.stl" in str(e.value)
