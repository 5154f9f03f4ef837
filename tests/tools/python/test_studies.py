"""jointsynth.rom / read_rom and jointsynth.invivo / read_invivo: equal to the CLI's `rom` and
`invivo` bit for bit on the same scene (every column of rom.csv and invivo.csv by its header, the
JSON apart from timings), their errors, and a map stopped by the progress callback resuming to the
same map. phantom_joint() writes the phantom the CLI's `phantom-joint` writes."""
import json

import numpy as np
import pytest

import jointsynth as js
from conftest import SCENES, cli
from test_simulate import same_path, without_timings


def same_table(a: np.ndarray, b: np.ndarray, skip=("seconds",)) -> None:
    assert a.dtype.names == b.dtype.names
    for name in a.dtype.names:
        if name in skip:
            continue
        if a.dtype[name].kind == "f":
            assert np.array_equal(a[name], b[name], equal_nan=True), name
        else:
            assert np.array_equal(a[name], b[name]), name


def test_rom_equals_the_cli(two_cubes, tmp_path):
    grid = ["horizontal=0:0.5:0.25", "depth=-0.25:0.25:0.25"]
    cli("rom", str(two_cubes), "--grid", grid[0], "--grid", grid[1], "--out", str(tmp_path / "cli"), "--threads", "1",
        "--no-boundary", "--quiet")
    theirs = js.read_rom(tmp_path / "cli")
    scene = js.Scene.load(two_cubes)
    mine = js.rom(scene, [("horizontal", 0, 0.5, 0.25), "depth=-0.25:0.25:0.25"], out=tmp_path / "py", threads=2)
    assert mine.nodes.shape == (9,) and theirs.nodes.shape == (9,)
    same_table(mine.nodes, theirs.nodes)
    assert without_timings(mine.info) == without_timings(theirs.info)
    assert mine.region == theirs.region and mine.region is not None
    assert (tmp_path / "py" / "f.png").exists()  # a folder gets the heat maps too
    bare = js.rom(scene, {"horizontal": (0, 0.5, 0.25), "depth": (-0.25, 0.25, 0.25)})
    same_table(bare.nodes, mine.nodes)
    assert bare.dir is None


def test_rom_errors_and_a_stopped_map_resumes(two_cubes, tmp_path):
    scene = js.Scene.load(two_cubes)
    with pytest.raises(js.Error) as e:
        js.rom(scene, ["horizontal=0:1:0.25"])
    assert e.value.field == "grid"
    with pytest.raises(js.Error) as e:
        js.rom(scene, ["vertical=0:1:0.5", "depth=0:1:0.5"])
    assert e.value.field == "grid"
    with pytest.raises(js.Error) as e:
        js.rom(scene, ["horizontal=0:1:0.5", "depth=0:1:0.5"], threshold=2)
    assert e.value.field == "threshold"
    grid = ["horizontal=0:0.5:0.25", "depth=0:0.5:0.25"]
    whole = js.rom(scene, grid)

    def stop_at_four(done, total, text):
        assert total == 9
        if done == 4:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        js.rom(scene, grid, out=tmp_path / "map", progress=stop_at_four)
    with pytest.raises(js.Error):
        js.rom(scene, grid, out=tmp_path / "map")  # an earlier map: resume or force
    resumed = js.rom(scene, grid, out=tmp_path / "map", resume=True)
    same_table(resumed.nodes, whole.nodes)


def translation_csv(xs, base=(5.0, 1.0, 2.0)):
    rows = ["frame,m00,m01,m02,m03,m10,m11,m12,m13,m20,m21,m22,m23,m30,m31,m32,m33"]
    for k, x in enumerate(xs):
        t = (base[0] + x, base[1], base[2])
        rows.append(f"{k + 7},1,0,0,{t[0]!r},0,1,0,{t[1]!r},0,0,1,{t[2]!r},0,0,0,1")
    return "\n".join(rows) + "\n"


def test_invivo_equals_the_cli(two_cubes, tmp_path):
    # The calcaneus stands still in the lab, the cube slides 0.1 ... 0.9 mm (a translation step).
    (tmp_path / "c.csv").write_text(translation_csv([0, 0, 0, 0]))
    (tmp_path / "t.csv").write_text(translation_csv([0.1, 0.35, 0.6, 0.9]))
    cli("invivo", str(two_cubes), "--fixed-kinematics", str(tmp_path / "c.csv"), "--moving-kinematics",
        str(tmp_path / "t.csv"), "--out", str(tmp_path / "cli"), "--threads", "1")
    theirs = js.read_invivo(tmp_path / "cli")
    mine = js.invivo(js.Scene.load(two_cubes), tmp_path / "c.csv", tmp_path / "t.csv", out=tmp_path / "py", threads=1)
    assert mine.frames.shape == (4,)
    same_table(mine.frames, theirs.frames)
    assert without_timings(mine.summary) == without_timings(theirs.summary)
    same_path(mine.run.path, theirs.run.path)
    assert mine.verdict == theirs.verdict
    assert mine.summary["fixed_axis"]["available"] is False
    bare = js.invivo(js.Scene.load(two_cubes), tmp_path / "c.csv", tmp_path / "t.csv")
    same_table(bare.frames, mine.frames)
    # stability=True as --stability: the same band and variants as the CLI's, each variant seen by
    # the progress callback.
    cli("invivo", str(two_cubes), "--fixed-kinematics", str(tmp_path / "c.csv"), "--moving-kinematics",
        str(tmp_path / "t.csv"), "--out", str(tmp_path / "cli_band"), "--threads", "1", "--stability")
    theirs_band = js.read_invivo(tmp_path / "cli_band").summary["stability"]
    seen = []
    banded = js.invivo(js.Scene.load(two_cubes), tmp_path / "c.csv", tmp_path / "t.csv", threads=1, stability=True,
                       progress=lambda done, total, text: seen.append(text))
    assert banded.summary["stability"] == theirs_band
    names = [v["name"] for v in theirs_band["variants"]]
    assert len(names) >= 2 and all(("stability: " + n) in seen for n in names)
    # The verdict names exactly the variants whose band exceeds 1 deg.
    for v in theirs_band["variants"]:
        assert ((v["name"] + " ") in banded.verdict["text"]) == (v["band_deg"] > 1.0), (v["name"], banded.verdict["text"])
    assert "stability" not in bare.summary or not bare.summary["stability"]
    with pytest.raises(js.Error) as e:
        js.invivo(js.Scene.load(two_cubes), tmp_path / "c.csv", tmp_path / "t.csv", out=tmp_path / "py")
    assert "invivo.json" in e.value.file
    # The cube 25 mm from its scanned place in every frame: another subject's kinematics (mean over
    # 20 mm), refused naming the moving file unless allow_far, as the CLI's --allow-far.
    (tmp_path / "far.csv").write_text(translation_csv([25, 25, 25, 25]))
    with pytest.raises(js.Error) as e:
        js.invivo(js.Scene.load(two_cubes), tmp_path / "c.csv", tmp_path / "far.csv")
    assert e.value.file == str(tmp_path / "far.csv") and "--allow-far" in e.value.message
    (tmp_path / "bad.csv").write_text("1,0,0,0,0,1,0,0,0,0,1,0,0,0,0\n")
    with pytest.raises(js.Error) as e:
        js.invivo(js.Scene.load(two_cubes), tmp_path / "c.csv", tmp_path / "bad.csv")
    assert e.value.file == str(tmp_path / "bad.csv") and e.value.line == 1 and e.value.field == "columns"


def test_phantom_joint_equals_the_cli(tmp_path):
    mine = js.phantom_joint(tmp_path / "py", inclination_deg=30, deviation_deg=10, voxel_mm=1.0)
    cli("phantom-joint", "--kind", "barrel", "--inclination-deg", "30", "--deviation-deg", "10", "--voxel-mm", "1",
        "--out", str(tmp_path / "cli"))
    assert mine["scene"].read_text() == (tmp_path / "cli" / "scene.toml").read_text()
    assert json.loads(mine["truth"].read_text()) == json.loads((tmp_path / "cli" / "truth.json").read_text())
    a = mine["axis_direction"]
    assert a.shape == (3,) and abs(np.linalg.norm(a) - 1) < 1e-12
    assert abs(np.degrees(np.arcsin(a[1])) - 30) < 1e-9  # inclination above the x-z plane
    with pytest.raises(js.Error):
        js.phantom_joint(tmp_path / "py")  # the files exist: force to replace them
    with pytest.raises(js.Error) as e:
        js.phantom_joint(tmp_path / "x", kind="sphere")
    assert e.value.field == "kind"
