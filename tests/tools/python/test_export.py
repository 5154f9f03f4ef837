"""jointsynth.export_opensim: the same files as `jointsynth export RUN --format opensim`, byte for byte
(the model, the joint fragment, the motion and both meshes), through Run.export_opensim too; its
options and errors. (The model itself is checked by tests/sim/run/opensim_export_test.py.)"""
import xml.etree.ElementTree as ET

import pytest

import jointsynth as js
from conftest import cli


def test_export_equals_the_cli(two_cubes, tmp_path):
    run = js.Scene.load(two_cubes).simulate(tmp_path / "run", threads=1)
    mine = run.export_opensim(tmp_path / "py")
    cli("export", str(tmp_path / "run"), "--format", "opensim", "--out", str(tmp_path / "cli"))
    assert mine["model"].name == "model.osim" and mine["joint"].name == "custom_joint.xml"
    assert mine["motion"].name == "motion.mot" and [m.name for m in mine["meshes"]] == ["lower.stl", "upper.stl"]
    for f in [mine["model"], mine["joint"], mine["motion"], *mine["meshes"]]:
        assert f.read_bytes() == (tmp_path / "cli" / f.name).read_bytes(), f.name
    # Options: the joint's name prefixes the coordinate's; the density scales the masses.
    other = js.export_opensim(tmp_path / "run", tmp_path / "named", joint_name="talocalcaneal", density_kg_m3=2800)
    root = ET.parse(other["model"]).getroot()
    joint = root.find("Model/JointSet/objects/CustomJoint")
    assert joint.get("name") == "talocalcaneal"
    assert joint.find("coordinates/Coordinate").get("name").startswith("talocalcaneal_")
    base = ET.parse(mine["model"]).getroot()
    for a, b in zip(base.iter("mass"), root.iter("mass")):
        assert float(b.text) == pytest.approx(2 * float(a.text), rel=1e-15)


def test_export_errors(two_cubes, tmp_path):
    run = js.Scene.load(two_cubes).simulate(tmp_path / "run", threads=1)
    run.export_opensim(tmp_path / "out")
    with pytest.raises(js.Error) as e:
        run.export_opensim(tmp_path / "out")  # not empty: force to overwrite
    assert e.value.file == str(tmp_path / "out") and "force" in e.value.message
    run.export_opensim(tmp_path / "out", force=True)
    with pytest.raises(js.Error) as e:
        js.export_opensim(tmp_path / "run", tmp_path / "bad", joint_name="has space")
    assert e.value.field == "joint_name"
    with pytest.raises(js.Error) as e:
        js.Scene.load(two_cubes).simulate().export_opensim(tmp_path / "x")  # a run without a folder
    assert e.value.field == "dir"
    with pytest.raises(js.Error) as e:
        js.export_opensim(tmp_path / "nothing", tmp_path / "y")
    assert "nothing" in e.value.file
