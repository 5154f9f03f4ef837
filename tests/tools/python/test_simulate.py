"""Scene.simulate and read_run: the Run's arrays (dtypes, shapes, every path.csv column by header),
the module's results equal to the CLI's bit for bit on the same scene (path, transforms, run.json's
axis and warnings), the run-folder lifecycle (refuse, force, resume), the progress callback, the GIL
released while a run goes on (another Python thread runs meanwhile), and a clean stop on Ctrl-C: a
KeyboardInterrupt raised by the progress callback, or SIGINT delivered to the process."""
import json
import os
import signal
import threading
import time

import numpy as np
import pytest

import jointsynth as js
from conftest import SCENES, cli

def fnv1a64(data: bytes) -> str:
    """FNV-1a 64 of `data` as 16 hex digits (run.json's "files"), written from its definition."""
    h = 0xcbf29ce484222325
    for byte in data:
        h = ((h ^ byte) * 0x100000001b3) & 0xFFFFFFFFFFFFFFFF
    return f"{h:016x}"


def timing(key: str) -> bool:
    """The JSON files' wall times (seconds_in_steps, total_seconds, ...) and the worker count."""
    return "seconds" in key or key == "threads"


def without_timings(value):
    """run.json (rom.json, invivo.json) without wall times: the only numbers that differ between two
    runs of one scene."""
    if isinstance(value, dict):
        return {k: without_timings(v) for k, v in value.items() if not timing(k)}
    if isinstance(value, list):
        return [without_timings(v) for v in value]
    return value


def same_path(a: np.ndarray, b: np.ndarray) -> None:
    assert a.dtype.names == b.dtype.names
    for name in a.dtype.names:
        if name == "seconds":
            continue
        if a.dtype[name].kind == "f":
            # Bit for bit: equal values and NaN (empty cells) in the same places.
            assert np.array_equal(a[name], b[name], equal_nan=True), name
        else:
            assert np.array_equal(a[name], b[name]), name


def test_run_arrays_and_dtypes(two_cubes):
    run = js.Scene.load(two_cubes).simulate(threads=1)
    header = "step,x_mm,y_mm,z_mm,roll_deg,pitch_deg,yaw_deg,volume_mm3,D_mm,area_mm2,f,iterations,evaluations," \
             "stop_reason,seconds,decision"
    # Every column path.csv has, in order (at least these; later columns are appended by name).
    assert run.path.dtype.names[:16] == tuple(header.split(","))
    assert run.path.shape == (5,)
    for name in ("step", "x_mm", "f", "iterations", "seconds"):
        assert run.path.dtype[name] == np.float64
    assert run.path.dtype["stop_reason"].kind == "U" and run.path.dtype["decision"].kind == "U"
    n = int(run.feasible.sum())
    assert run.transforms.shape == (n, 4, 4) and run.transforms.dtype == np.float64
    assert run.transform_steps.shape == (n,)
    assert np.allclose(run.transforms[:, 3, :], [0, 0, 0, 1])
    assert np.array_equal(run.transform_steps, run.path["step"][run.feasible])
    assert isinstance(run.axis, dict) and "inclination_deg" in run.axis
    assert set(run.warnings) >= {"d_floor", "trust_region", "non_finite", "per_step"}
    assert run.dir is None and run.complete


def test_module_equals_cli_bit_for_bit(tmp_path):
    scene_file = SCENES / "ellipsoid_in_track.toml"  # the robust method (tracking), 16 steps
    scene = js.Scene.load(scene_file, method="robust")
    # Shorten it: the first 4 steps through the CLI's --max-steps and the module's max_steps.
    cli("simulate", str(scene_file), "--out", str(tmp_path / "cli"), "--no-report", "--threads", "2", "--max-steps", "4",
        "--quiet")
    mine = js.Scene.load(scene_file).simulate(tmp_path / "py", threads=1, max_steps=4)
    theirs = js.read_run(tmp_path / "cli")
    same_path(mine.path, theirs.path)
    assert np.array_equal(mine.transforms, theirs.transforms)
    assert np.array_equal(mine.transform_steps, theirs.transform_steps)
    # run.json's "files" hashes path.csv, whose seconds column is a wall time: compared apart.
    mine_files, their_files = mine.info["files"], theirs.info["files"]
    assert without_timings({**mine.info, "files": None}) == without_timings({**theirs.info, "files": None})
    assert mine_files["scene.toml"] == their_files["scene.toml"]
    assert mine_files["transforms.csv"] == their_files["transforms.csv"]
    assert mine.axis == theirs.axis
    # What the module wrote is what the CLI wrote (apart from the seconds), and what it returned.
    again = js.read_run(tmp_path / "py")
    same_path(again.path, mine.path)
    assert again.info == mine.info
    for name in ("scene.toml", "path.csv", "transforms.csv"):
        for folder, files in (("py", mine_files), ("cli", their_files)):
            assert files[name] == {"fnv1a64": fnv1a64((tmp_path / folder / name).read_bytes())}, (folder, name)
    assert (tmp_path / "py" / "transforms.csv").read_bytes() == (tmp_path / "cli" / "transforms.csv").read_bytes()
    assert (tmp_path / "py" / "state.txt").read_text().count("\n") == (tmp_path / "cli" / "state.txt").read_text().count("\n")
    # Without a folder: the same numbers.
    bare = js.Scene.load(scene_file).simulate(threads=2, max_steps=4)
    same_path(bare.path, mine.path)
    assert np.array_equal(bare.transforms, mine.transforms)
    assert scene.method == "robust"


def test_folder_lifecycle_and_progress(two_cubes, tmp_path):
    scene = js.Scene.load(two_cubes)
    seen = []
    run = scene.simulate(tmp_path / "run", threads=1, progress=lambda done, total, text: seen.append((done, total, text)))
    assert [s[:2] for s in seen] == [(k, 5) for k in range(1, 6)]
    assert seen[0][2].startswith("horizontal=0 mm")
    assert run.dir == tmp_path / "run" and (tmp_path / "run" / "path.csv").exists()
    with pytest.raises(js.Error) as e:
        scene.simulate(tmp_path / "run")
    assert e.value.file == str(tmp_path / "run" / "path.csv") and "--force" in e.value.message
    forced = scene.simulate(tmp_path / "run", force=True)
    same_path(forced.path, run.path)
    with pytest.raises(js.Error) as e:
        scene.simulate(resume=True)
    assert e.value.field == "resume"
    with pytest.raises(js.Error) as e:
        scene.simulate(threads=0)
    assert e.value.field == "threads" and "got 0" in e.value.message
    with pytest.raises(js.Error):
        scene.simulate(report=True)  # a report needs a folder


def test_keyboard_interrupt_from_the_progress_callback_stops_cleanly_and_resumes(two_cubes, tmp_path):
    scene = js.Scene.load(two_cubes)
    whole = scene.simulate()

    def stop_after_two(done, total, text):
        if done == 2:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        scene.simulate(tmp_path / "run", progress=stop_after_two)
    part = js.read_run(tmp_path / "run")
    assert part.path.shape == (2,) and not part.complete  # consistent: two steps, resumable
    same_path(part.path, whole.path[:2])
    rest = scene.simulate(tmp_path / "run", resume=True)
    same_path(rest.path, whole.path)
    # Any other exception from the callback is raised as it is, the same way.
    with pytest.raises(ZeroDivisionError):
        scene.simulate(tmp_path / "other", progress=lambda d, t, s: 1 / 0)
    assert js.read_run(tmp_path / "other").path.shape == (1,)


def long_track(tmp_path, by="0.05"):
    """The track scene stepped finely (hundreds of steps, seconds): a run that is still going when a
    signal or another thread looks at it."""
    text = (SCENES / "ellipsoid_in_track.toml").read_text()
    assert "by = 1.5" in text
    (tmp_path / "long.toml").write_text(text.replace("by = 1.5", f"by = {by}", 1))
    return js.Scene.load(tmp_path / "long.toml")


def test_sigint_stops_a_run_cleanly(tmp_path):
    # SIGINT arrives once the first step is on disk, while hundreds remain.
    scene = long_track(tmp_path)
    out = tmp_path / "run"

    def interrupt_after_first_step():
        deadline = time.monotonic() + 120
        while not (out / "path.csv").exists() and time.monotonic() < deadline:
            time.sleep(0.01)
        os.kill(os.getpid(), signal.SIGINT)

    t = threading.Thread(target=interrupt_after_first_step)
    t.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            scene.simulate(out, threads=1)
    finally:
        t.join()
    part = js.read_run(out)
    total = len(scene.step_values)
    assert 1 <= part.path.shape[0] < total and not part.complete
    assert json.loads((out / "run.json").read_text())["complete"] is False


def test_the_gil_is_released_while_a_run_goes_on(tmp_path):
    scene = long_track(tmp_path, by="0.25")
    ticks = []
    stop = threading.Event()

    def count():
        while not stop.is_set():
            ticks.append(time.monotonic())
            time.sleep(0.001)

    t = threading.Thread(target=count)
    t.start()
    try:
        time.sleep(0.05)
        start = time.monotonic()
        run = scene.simulate(threads=1, max_steps=30)  # no progress callback: no Python runs in the call
        end = time.monotonic()
    finally:
        stop.set()
        t.join()
    assert run.path.shape == (30,)
    inside = [x for x in ticks if start < x < end]
    # With the GIL held throughout, the counting thread could not run during the call at all.
    assert len(inside) >= 10, (len(inside), end - start)
