"""jointsynth: how a joint moves, predicted from one scan (docs/python.md).

Scenes load from scene files or are made from two bones; a scene evaluates single poses (contact),
synthesises the path of motion (simulate), maps the range of motion (rom) and is compared with
measured kinematics (invivo). Results come back as numpy arrays read by their CSV headers (every
column the library writes, pandas-ready), the same numbers the CLI writes into its run folders.
Long calls release the GIL and stop cleanly on Ctrl-C (KeyboardInterrupt) or when a progress
callback raises; a stopped run with a folder is consistent and resumable (resume=True).
Bad input raises jointsynth.Error, with the file, line and field of the CLI's one-line message.
"""
from __future__ import annotations

import json
import os
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Mapping, Sequence

import numpy as np

from . import _jointsynth as _core
from ._error import Error
from ._tables import parse_table, read_table, transforms_from_table

__version__: str = _core.__version__

__all__ = [
    "Error", "Scene", "Run", "Rom", "InVivo", "read_run", "read_rom", "read_invivo", "read_table", "rom",
    "invivo", "export_opensim", "phantom_joint", "__version__",
]

Progress = Callable[[int, int, str], Any]
PathLike = "str | os.PathLike[str]"


def _threads(threads: int | None) -> int:
    """None: every hardware thread, as the CLI's default (results do not depend on it)."""
    if threads is None:
        return max(1, min(256, os.cpu_count() or 1))
    return int(threads)


def _path(value: Any) -> Path | None:
    return None if value is None else Path(os.fspath(value))


def _read_json(file: Path) -> dict:
    try:
        return json.loads(file.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise Error.of(str(file), 0, "", "no such file") from None
    except json.JSONDecodeError as e:
        raise Error.of(str(file), e.lineno, "", f"not JSON: {e.msg}") from None


@dataclass
class Run:
    """A path of motion: what a run folder holds (path.csv, transforms.csv, run.json).

    path: path.csv as a structured array, one row per step, every column by its header (pose
      columns in mm and degrees relative to the scanned pose, in the motion frame; an infeasible
      step's measures NaN). transforms: (n, 4, 4) float64, the moving body's world motion (mm) at
      each feasible step, with transform_steps (n,) its stepped values. axis and warnings: run.json's
      objects. info: the whole run.json. dir: the run folder (None for a run without one).
    complete is False for a run that max_steps (or an interrupted CLI) left unfinished.
    """

    path: np.ndarray
    transforms: np.ndarray
    transform_steps: np.ndarray
    info: dict
    dir: Path | None = None

    @property
    def axis(self) -> dict:
        return self.info.get("axis", {})

    @property
    def warnings(self) -> dict:
        return self.info.get("warnings", {})

    @property
    def complete(self) -> bool:
        return bool(self.info.get("complete", True))

    @property
    def feasible(self) -> np.ndarray:
        """(n,) bool: the steps with a pose (stop_reason is not "infeasible")."""
        return self.path["stop_reason"] != "infeasible"

    def export_opensim(self, out: PathLike | None = None, **options: Any) -> dict:
        """export_opensim(self.dir, out, **options); the run must have a folder."""
        if self.dir is None:
            raise Error.of("", 0, "dir", "this run has no folder: simulate(out=...) to export it")
        return export_opensim(self.dir, out, **options)

    @classmethod
    def _from_texts(cls, texts: Mapping[str, Any], dir: Path | None, source: str) -> "Run":
        path = parse_table(texts["path_csv"], f"{source}/path.csv")
        steps, matrices = transforms_from_table(parse_table(texts["transforms_csv"], f"{source}/transforms.csv"),
                                                f"{source}/transforms.csv")
        return cls(path, matrices, steps, json.loads(texts["run_json"]), dir)


@dataclass
class Rom:
    """A range-of-motion map: nodes (rom.csv, one row per grid node, every column by its header) and
    info (rom.json: the grid, the sweep, the feasible region when complete). dir: its folder or None."""

    nodes: np.ndarray
    info: dict
    dir: Path | None = None

    @property
    def region(self) -> dict | None:
        return self.info.get("region")


@dataclass
class InVivo:
    """An in-vivo comparison: frames (invivo.csv, one row per measured frame), summary (invivo.json:
    model, no_coupling, fixed_axis, the verdict), run (the synthesised path). dir: its folder or None."""

    frames: np.ndarray
    summary: dict
    run: Run
    dir: Path | None = None

    @property
    def verdict(self) -> dict:
        return self.summary.get("verdict", {})


class Scene:
    """A loaded scene: both bodies voxelised, immutable (load it once, evaluate it many times).

    Scene.load(file) reads a scene file; Scene.from_bones(fixed, moving, side=...) makes one from two
    bones as `jointsynth joint-scene` does.
    """

    def __init__(self, core: Any):
        self._core = core
        self._info = core.info()

    # -- making scenes -----------------------------------------------------------------------------
    @classmethod
    def load(cls, file: PathLike, *, data: PathLike | None = None, method: str | None = None) -> "Scene":
        """Reads a scene file (strict TOML, scenes/README.md). data: what ${JOINTSYNTH_DATA} expands to
        (default: the environment variable). method: "robust" or "thesis" replaces the file's method."""
        return cls(_core._Scene.load(Path(os.fspath(file)), _path(data), method))

    @classmethod
    def from_bones(cls, fixed: PathLike, moving: PathLike, *, side: str, superior: Sequence[float] = (0, 0, 1),
                   step: str = "yaw", from_: float | None = None, to: float | None = None, by: float | None = None,
                   voxel_mm: float = 0.5, frame: str = "scanner", method: str = "robust",
                   fixed_name: str = "calcaneus", moving_name: str = "talus", data: PathLike | None = None,
                   out: PathLike | None = None, force: bool = False) -> "Scene":
        """A complete subtalar scene from two bones (meshes, or "FILE.nii.gz:LABEL"), as
        `jointsynth joint-scene` derives it: frame and anatomy from the bones, the stepped DOF (default
        yaw, -12 ... 12 deg by 1 unless from_/to/by, in degrees or mm), V0 by the press rule. side:
        "right" or "left". out: also write the scene file there (force to overwrite)."""
        return cls(_core._Scene.from_bones(os.fspath(fixed), os.fspath(moving), side, [float(v) for v in superior],
                                           step, from_, to, by, float(voxel_mm), frame, method, fixed_name,
                                           moving_name, _path(data), _path(out), bool(force)))

    # -- what it is --------------------------------------------------------------------------------
    @property
    def file(self) -> Path:
        return Path(self._info["file"])

    @property
    def method(self) -> str:
        return self._info["method"]

    @property
    def step(self) -> str:
        """The stepped DOF: horizontal, vertical, depth, roll, pitch or yaw."""
        return self._info["step"]

    @property
    def step_unit(self) -> str:
        return self._info["step_unit"]

    @property
    def step_values(self) -> np.ndarray:
        """(n,) the stepped values in mm or degrees, as path.csv's `step` column writes them."""
        return self._info["step_values"].copy()

    @property
    def fixed_name(self) -> str:
        return self._info["fixed"]

    @property
    def moving_name(self) -> str:
        return self._info["moving"]

    @property
    def voxel_mm(self) -> float:
        return self._info["voxel_mm"]

    @property
    def origin_mm(self) -> np.ndarray:
        """(3,) the moving body's rotation centre in world mm."""
        return self._info["origin_mm"].copy()

    @property
    def R_WN(self) -> np.ndarray:
        """(3, 3) the motion frame in world: columns horizontal, vertical, depth."""
        return self._info["R_WN"].copy()

    @property
    def anatomy(self) -> dict:
        """{"superior", "anterior", "medial"}: (3,) world directions (the scene's [anatomy])."""
        return {k: v.copy() for k, v in self._info["anatomy"].items()}

    @property
    def toml(self) -> str:
        """The fully resolved scene, as `jointsynth scene SCENE --print` prints it."""
        return self._core.toml()

    def print(self, file: Any = None) -> None:
        """Prints the resolved scene (self.toml) to `file` (default sys.stdout)."""
        print(self.toml, end="", file=file if file is not None else sys.stdout)

    def __repr__(self) -> str:
        return (f"Scene({str(self.file)!r}, method={self.method!r}, step={self.step!r}, "
                f"{len(self.step_values)} steps, {self.fixed_name!r} fixed, {self.moving_name!r} moving)")

    # -- evaluating it -----------------------------------------------------------------------------
    def contact(self, pose: Sequence[float] | None = None, *, fixed_y: bool = False, cull: bool = True,
                sweep: bool = True) -> dict:
        """One pose, as `jointsynth contact --json`: pose = x, y, z (mm), roll, pitch, yaw (degrees)
        relative to the scanned pose (None: the scene's first step). Returns a dict: "pose" (6,) after
        the V0 search (y solved, unless fixed_y), "fixed_y", "feasible", every measure the library
        names (volume_mm3, area_mm2, y_mm, y_contact_mm, y_noncontact_mm, D_mm, f, overlap_evaluations,
        bullet_sweeps, and whatever a criterion adds) with None where undefined, and "reason" (why an
        infeasible pose is infeasible; None when feasible)."""
        values = None if pose is None else [float(v) for v in np.asarray(pose, dtype=np.float64).ravel()]
        return self._core.contact(values, bool(fixed_y), bool(cull), bool(sweep))

    def simulate(self, out: PathLike | None = None, *, threads: int | None = None, progress: Progress | None = None,
                 resume: bool = False, force: bool = False, max_steps: int = -1, cull: bool = True,
                 report: bool = False, exhaustive: bool = False) -> Run:
        """The path of motion, as `jointsynth simulate` (or `exhaustive`): out, the run folder (None:
        nothing written), written after every step; resume continues it, force replaces it. threads:
        workers (None: all; results do not depend on it). progress(done, total, message) after each
        step; an exception it raises (or Ctrl-C) ends the run after that step and is raised here.
        report: also the animation, plots and index.html (needs out)."""
        texts = self._core.simulate(_path(out), _threads(threads), progress, bool(resume), bool(force),
                                    int(max_steps), bool(cull), bool(report), bool(exhaustive))
        source = os.fspath(out) if out is not None else "<simulate>"
        return Run._from_texts(texts, _path(out), source)

    def write_surfaces(self, dir: PathLike) -> list[Path]:
        """Both bodies' surfaces at the scanned pose as STL (world mm): dir/<fixed>.stl, dir/<moving>.stl."""
        return [Path(p) for p in self._core.write_surfaces(Path(os.fspath(dir)))]


# -- studies -----------------------------------------------------------------------------------------
def _grid_text(axis: Any) -> str:
    if isinstance(axis, str):
        return axis
    dof, start, stop, by = axis
    return f"{dof}={float(start)!r}:{float(stop)!r}:{float(by)!r}"


def rom(scene: Scene, grid: Sequence[Any] | Mapping[str, Sequence[float]], *, out: PathLike | None = None,
        threshold: float = 0.5, threads: int | None = None, progress: Progress | None = None, resume: bool = False,
        force: bool = False, boundary: bool = False, max_nodes: int = -1, cull: bool = True) -> Rom:
    """A range-of-motion map, as `jointsynth rom`: grid = two axes, each "DOF=FROM:TO:BY" or
    (dof, from, to, by) (mm or degrees), or a dict {dof: (from, to, by)}. out: the map folder (None:
    nothing written; with it the heat maps too, and boundary/ when boundary=True). The region is the
    feasible nodes with f >= threshold * the best f."""
    axes = [f"{k}={float(v[0])!r}:{float(v[1])!r}:{float(v[2])!r}" for k, v in grid.items()] \
        if isinstance(grid, Mapping) else [_grid_text(a) for a in grid]
    texts = _core._rom(scene._core, axes, _path(out), float(threshold), _threads(threads), progress, bool(resume),
                       bool(force), bool(boundary), int(max_nodes), bool(cull))
    source = os.fspath(out) if out is not None else "<rom>"
    return Rom(parse_table(texts["rom_csv"], f"{source}/rom.csv"), json.loads(texts["rom_json"]), _path(out))


def invivo(scene: Scene, fixed_kinematics: PathLike, moving_kinematics: PathLike, *, out: PathLike | None = None,
           threads: int | None = None, progress: Progress | None = None, force: bool = False,
           cull: bool = True, allow_far: bool = False, stability: bool = False) -> InVivo:
    """The synthesised path against measured kinematics, as `jointsynth invivo` (JMA text or
    `frame,m00..m33` CSV files, one 4x4 per frame). out: the result folder (None: nothing written).
    allow_far: compare even kinematics far from the scanned pose (as --allow-far). stability: rerun
    the path with the model's uncertain inputs changed one at a time (as --stability); the band is
    summary["stability"], and progress sees each variant as "stability: <name>"."""
    texts = _core._invivo(scene._core, Path(os.fspath(fixed_kinematics)), Path(os.fspath(moving_kinematics)),
                          _path(out), _threads(threads), progress, bool(force), bool(cull), bool(allow_far),
                          bool(stability))
    source = os.fspath(out) if out is not None else "<invivo>"
    run_dir = _path(out) / "run" if out is not None else None
    return InVivo(parse_table(texts["invivo_csv"], f"{source}/invivo.csv"), json.loads(texts["invivo_json"]),
                  Run._from_texts(texts, run_dir, f"{source}/run"), _path(out))


# -- folders the CLI (or this module) wrote -------------------------------------------------------------
def read_run(dir: PathLike) -> Run:
    """A run folder (`jointsynth simulate --out DIR`): path.csv, transforms.csv and run.json."""
    d = Path(os.fspath(dir))
    steps, matrices = transforms_from_table(read_table(d / "transforms.csv"), str(d / "transforms.csv"))
    info = _read_json(d / "run.json")
    return Run(read_table(d / "path.csv"), matrices, steps, info, d)


def read_rom(dir: PathLike) -> Rom:
    """A map folder (`jointsynth rom --out DIR`): rom.csv and rom.json."""
    d = Path(os.fspath(dir))
    return Rom(read_table(d / "rom.csv"), _read_json(d / "rom.json"), d)


def read_invivo(dir: PathLike) -> InVivo:
    """An in-vivo folder (`jointsynth invivo --out DIR`): invivo.csv, invivo.json and the run in run/."""
    d = Path(os.fspath(dir))
    return InVivo(read_table(d / "invivo.csv"), _read_json(d / "invivo.json"), read_run(d / "run"), d)


# -- export and phantoms ----------------------------------------------------------------------------
def export_opensim(run_dir: PathLike, out: PathLike | None = None, *, model_name: str = "jointsynth",
                   joint_name: str = "subtalar", density_kg_m3: float = 1400.0, force: bool = False) -> dict:
    """`jointsynth export RUN --format opensim` (docs/opensim.md): an OpenSim 4 model whose CustomJoint
    carries the run's path. out: default run_dir/opensim. Returns {"model": model.osim,
    "joint": custom_joint.xml, "motion": motion.mot, "meshes": [<fixed>.stl, <moving>.stl]}."""
    run = Path(os.fspath(run_dir))
    target = run / "opensim" if out is None else Path(os.fspath(out))
    files = [Path(p) for p in _core._export_opensim(run, target, model_name, joint_name, float(density_kg_m3),
                                                    bool(force))]
    return {"model": files[0], "joint": files[1], "motion": files[2], "meshes": files[3:]}


def phantom_joint(out: PathLike, *, kind: str = "barrel", inclination_deg: float = 42.0, deviation_deg: float = 16.0,
                  voxel_mm: float = 0.5, force: bool = False) -> dict:
    """A screw-joint phantom with a known axis, as `jointsynth phantom-joint`: out/labels.nii.gz
    (label 1 the fixed block, 2 the moving body), out/scene.toml, out/truth.json. Returns their paths
    and the true axis ("axis_direction", "axis_point_mm", world)."""
    d = _core._phantom_joint(Path(os.fspath(out)), kind, float(inclination_deg), float(deviation_deg),
                             float(voxel_mm), bool(force))
    return {k: (Path(v) if k in ("labels", "scene", "truth") else np.asarray(v, dtype=np.float64))
            for k, v in d.items()}
