#!/usr/bin/env python3
"""Every writing command on a full disk (ctest: full_disk_<command>, label hostile).

    full_disk.py JOINTSYNTH_EXE SCENES_DIR COMMAND [--keep DIR] [--list]

A command is run once on an ordinary folder (the reference: what it writes, how many bytes), then
again with its output on a small file system that is full but for k bytes, for k from 0 to just
below the reference's size (so that the disk fills up inside every file the command writes, or at
least in many places along the way). Each of those runs must either

  - succeed (exit 0), or
  - exit 1 with one line on stderr that names a path on the full file system,

and must leave no partial file: no `.tmp-` temporary, and every file that is there is complete (a
file the reference run also wrote, of a kind checked by its contents: JSON and TOML parse, CSV rows
have the header's width, SVG/HTML/VTK close their root element, PNG ends in IEND, GIF in its trailer,
MP4 holds its moov box, gzip decompresses, binary STL has its triangle count's size).

The full file system is a tmpfs mounted in a private mount namespace (`unshare -m`, as root). Where
that cannot be set up, the file size limit (`ulimit -f`, RLIMIT_FSIZE) stands in for it; where
neither works the test reports itself skipped (exit 77), except under CI=true, where it fails.
"""
import argparse
import gzip
import json
import os
import resource
import shutil
import struct
import subprocess
import sys
import tempfile
import tomllib

SKIP = 77
TIMEOUT_S = 300
PAGE = 4096


# ---------------------------------------------------------------------------------------------------
# Fixtures (tiny scenes: the two unit-voxel cubes) and the commands.

TWO_CUBES_KINEMATICS = 6  # frames


def translation_csv(xs):
    rows = ["frame," + ",".join("m%d%d" % (r, c) for r in range(4) for c in range(4))]
    for k, x in enumerate(xs):
        rows.append("%d,1,0,0,%r,0,1,0,3.0,0,0,1,0,0,0,0,1" % (k + 1, x))
    return "\n".join(rows) + "\n"


def identity_csv(n):
    rows = ["frame," + ",".join("m%d%d" % (r, c) for r in range(4) for c in range(4))]
    for k in range(n):
        rows.append("%d,1,0,0,0,0,1,0,0,0,0,1,0,0,0,0,1" % (k + 1))
    return "\n".join(rows) + "\n"


def make_fixtures(js, scenes, w):
    """The inputs every command reads, in the ordinary folder w."""
    shutil.copy(os.path.join(scenes, "two_cubes.toml"), os.path.join(w, "two_cubes.toml"))
    text = open(os.path.join(scenes, "two_cubes.toml")).read()
    with open(os.path.join(w, "grid.toml"), "w") as f:
        f.write(text + "\n[exhaustive]\nroll = { min = -2.0, max = 2.0, samples = 3 }\n")
    with open(os.path.join(w, "fixed.csv"), "w") as f:
        f.write(identity_csv(TWO_CUBES_KINEMATICS))
    with open(os.path.join(w, "moving.csv"), "w") as f:
        f.write(translation_csv([0.1 * k for k in range(TWO_CUBES_KINEMATICS)]))
    with open(os.path.join(w, "ops.toml"), "w") as f:
        f.write('version = 1\n[[op]]\ntool = "paint"\nplane = "axial"\nseed = [60, 60, 20]\nstructure = 1\n')
    # A closed cube mesh (ASCII STL), 10 mm.
    v = [(x, y, z) for x in (0, 10) for y in (0, 10) for z in (0, 10)]
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    stl = "solid cube\n"
    for a, b, c, d in quads:
        for t in ((a, b, c), (a, c, d)):
            stl += " facet normal 0 0 0\n  outer loop\n" + "".join("   vertex %g %g %g\n" % v[i] for i in t)
            stl += "  endloop\n endfacet\n"
    with open(os.path.join(w, "cube.stl"), "w") as f:
        f.write(stl + "endsolid cube\n")
    # Two box bones for joint-scene: a calcaneus 30 x 12 x 10 mm, a talus above and anterior of it.
    for name, box in (("calc.stl", ((0, 30), (0, 12), (0, 10))), ("talus.stl", ((12, 28), (1, 11), (10.5, 18)))):
        corners = [(x, y, z) for x in box[0] for y in box[1] for z in box[2]]
        text = "solid box\n"
        for a, b, c, d in quads:
            for t in ((a, b, c), (a, c, d)):
                text += " facet normal 0 0 0\n  outer loop\n" + "".join("   vertex %g %g %g\n" % corners[i] for i in t)
                text += "  endloop\n endfacet\n"
        with open(os.path.join(w, name), "w") as f:
            f.write(text + "endsolid box\n")
    run = lambda *a: subprocess.run([js, *a], capture_output=True, text=True, timeout=TIMEOUT_S)
    for args in (["phantom", os.path.join(w, "ph.nii.gz")],
                 ["simulate", os.path.join(w, "two_cubes.toml"), "--out", os.path.join(w, "run"), "--quiet",
                  "--no-report"],
                 ["phantom-joint", "--kind", "barrel", "--inclination-deg", "40", "--deviation-deg", "10",
                  "--voxel-mm", "1.0", "--out", os.path.join(w, "pj")]):
        r = run(*args)
        if r.returncode != 0:
            raise SystemExit("full_disk: fixture %s failed: %s" % (args[0], r.stderr))


# COMMAND: (argument list with {w} = the fixtures, {o} = the output folder on the full disk,
#           the output path the test checks under {o})
COMMANDS = {
    "simulate": ["simulate {w}/two_cubes.toml --out {o}/run --quiet"],
    "exhaustive": ["exhaustive {w}/grid.toml --out {o}/run --quiet"],
    "rom": ["rom {w}/two_cubes.toml --grid horizontal=0:1:0.25 --grid roll=-2:2:1 --out {o}/rom --quiet"],
    "invivo": ["invivo {w}/two_cubes.toml --fixed-kinematics {w}/fixed.csv --moving-kinematics {w}/moving.csv "
               "--out {o}/invivo"],
    "compare": ["compare {w}/two_cubes.toml --out {o}/cmp"],
    "plot": ["plot {w}/run --out {o}/plots --format png", "plot {w}/run --out {o}/plots_svg --format svg"],
    "render": ["render {w}/run --format gif --size 64x48 --out {o}/a.gif",
               "render {w}/run --format mp4 --size 64x48 --out {o}/a.mp4",
               "render {w}/run --format png --size 64x48 --out {o}/frames"],
    "export": ["export {w}/run --format vtp --out {o}/vtp", "export {w}/run --format stl --out {o}/stl",
               "export {w}/run --format ply --out {o}/ply"],
    "joint-scene": ["joint-scene --fixed {w}/calc.stl --moving {w}/talus.stl --side right --voxel-mm 1 "
                    "--out {o}/joint.toml"],
    "phantom": ["phantom {o}/ph.nii.gz --labels-out {o}/labels.nii.gz"],
    "phantom-joint": ["phantom-joint --kind barrel --inclination-deg 40 --deviation-deg 10 --voxel-mm 1.0 "
                      "--out {o}/pj"],
    "resample": ["resample {w}/ph.nii.gz {o}/res.nii --voxel-mm 0.9"],
    "reformat": ["reformat {w}/ph.nii.gz {o}/ref.mha --axes y,x,z"],
    "voxelize": ["voxelize {w}/cube.stl {o}/cube.nii.gz --voxel-mm 0.5"],
    "segment": ["segment {w}/ph.nii.gz --script {w}/ops.toml --out {o}/seg.seg.nrrd"],
    "slice": ["slice {w}/ph.nii.gz --plane axial --index 20 --out {o}/slice.png"],
    "validate": ["validate --phantoms --kinds barrel --out {o}/val --threads 2"],
}


# ---------------------------------------------------------------------------------------------------
# Is a file complete?

def complete(path):
    """None if the file at `path` is whole for its kind, else what is wrong with it."""
    name = os.path.basename(path)
    data = open(path, "rb").read()
    if not data:
        return "empty"
    ext = name.split(".", 1)[1] if "." in name else ""
    last = name.rsplit(".", 1)[-1]
    try:
        if last == "json":
            json.loads(data)
        elif last == "toml":
            tomllib.loads(data.decode())
        elif last in ("csv", "txt", "md", "pvd"):
            if not data.endswith(b"\n"):
                return "no final newline"
            if last == "csv":
                lines = data.decode().splitlines()
                width = lines[0].count(",")
                bad = [i + 1 for i, l in enumerate(lines) if l.count(",") != width and '"' not in l]
                if bad:
                    return "line %d has another width than the header" % bad[0]
            if last == "pvd" and b"</VTKFile>" not in data[-64:]:
                return "no </VTKFile>"
        elif last == "svg":
            if b"</svg>" not in data[-64:]:
                return "no </svg> at the end"
        elif last == "html":
            if b"</html>" not in data[-64:]:
                return "no </html> at the end"
        elif last in ("vtp", "vtk"):
            if last == "vtp" and b"</VTKFile>" not in data[-64:]:
                return "no </VTKFile> at the end"
        elif last == "png":
            if data[:8] != b"\x89PNG\r\n\x1a\n" or data[-12:-8] != b"\0\0\0\0" or data[-8:-4] != b"IEND":
                return "not a PNG ending in IEND"
        elif last == "gif":
            if data[:3] != b"GIF" or data[-1:] != b";":
                return "not a GIF ending in its trailer"
        elif last == "mp4":
            if b"moov" not in data or b"mdat" not in data:
                return "no moov/mdat box"
        elif last == "gz":
            gzip.decompress(data)
        elif last == "stl":
            if not data.startswith(b"solid"):
                n = struct.unpack_from("<I", data, 80)[0]
                if len(data) != 84 + 50 * n:
                    return "binary STL of %d triangles is %d bytes" % (n, len(data))
            elif b"endsolid" not in data[-128:]:
                return "no endsolid"
        elif last == "ply":
            if b"end_header" not in data:
                return "no PLY header"
        elif last in ("nii", "mha", "nrrd", "mhd", "raw"):
            pass  # the volume writers check what reached the disk (lying-writes in campaign.py)
        elif ext == "" and last == name:
            pass
    except Exception as e:  # noqa: BLE001 - any parse failure is an incomplete file
        return "does not parse: %s" % str(e).splitlines()[0][:120]
    return None


def files_under(root):
    out = {}
    for d, dirs, files in os.walk(root):
        for n in files:
            p = os.path.join(d, n)
            out[os.path.relpath(p, root)] = os.path.getsize(p)
        for n in dirs:
            p = os.path.join(d, n)
            if ".tmp-" in n:
                out[os.path.relpath(p, root) + "/"] = 0
    return out


# ---------------------------------------------------------------------------------------------------
# The full file system.

class TmpfsDisk:
    """A tmpfs of `size` bytes at `mount` (inside a private mount namespace), filled to leave `free`."""

    def __init__(self, mount):
        self.mount = mount

    def prepare(self, size, free):
        subprocess.run(["umount", self.mount], capture_output=True)
        r = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=%d,mode=0755" % size, "tmpfs", self.mount],
                           capture_output=True, text=True)
        if r.returncode != 0:
            raise OSError("mount: " + r.stderr.strip())
        fill = max(0, size - free)
        if fill:
            with open(os.path.join(self.mount, ".filler"), "wb") as f:
                try:
                    f.write(b"\0" * fill)
                except OSError:
                    pass
        os.makedirs(os.path.join(self.mount, "o"))
        return os.path.join(self.mount, "o"), None

    def cleanup(self):
        subprocess.run(["umount", self.mount], capture_output=True)


class FileSizeLimit:
    """RLIMIT_FSIZE: each file may grow to `free` bytes (the tool ignores SIGXFSZ and sees EFBIG)."""

    def __init__(self, folder):
        self.folder = folder

    def prepare(self, size, free):
        shutil.rmtree(self.folder, ignore_errors=True)
        os.makedirs(os.path.join(self.folder, "o"))
        limit = max(free, 1)
        return os.path.join(self.folder, "o"), lambda: resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))

    def cleanup(self):
        shutil.rmtree(self.folder, ignore_errors=True)


def run(js, command, w, o, preexec=None):
    args = command.format(w=w, o=o).split()
    try:
        return subprocess.run([js] + args, capture_output=True, text=True, timeout=TIMEOUT_S, cwd=w,
                              preexec_fn=preexec, stdin=subprocess.DEVNULL)
    except subprocess.TimeoutExpired:
        return None


def check_run(r, o, reference, label):
    """Problems of one run on the full disk (empty: fine)."""
    if r is None:
        return ["%s: no exit within %d s" % (label, TIMEOUT_S)]
    problems = []
    err = r.stderr.strip()
    if r.returncode not in (0, 1):
        problems.append("%s: exit %d: %s" % (label, r.returncode, err[-300:]))
    if r.returncode == 1:
        if len(err.splitlines()) != 1:
            problems.append("%s: stderr is not one line: %r" % (label, err[-400:]))
        elif o not in err and os.path.dirname(o) not in err:
            problems.append("%s: the error names no file on the full disk: %r" % (label, err))
    for rel, size in sorted(files_under(o).items()):
        if ".tmp-" in rel:
            problems.append("%s: left the temporary %s" % (label, rel))
            continue
        if rel not in reference:
            problems.append("%s: left %s, which the reference run does not write" % (label, rel))
            continue
        why = complete(os.path.join(o, rel))
        if why:
            problems.append("%s: left a partial %s (%d bytes): %s" % (label, rel, size, why))
    return problems


def free_levels(total):
    """Free bytes to leave: from nothing to just under what the command writes."""
    fractions = (0.0, 0.01, 0.03, 0.1, 0.2, 0.35, 0.5, 0.65, 0.8, 0.9, 0.97)
    levels = sorted({int(total * f) // PAGE * PAGE for f in fractions})
    return levels


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("exe")
    ap.add_argument("scenes")
    ap.add_argument("command", nargs="?")
    ap.add_argument("--list", action="store_true")
    ap.add_argument("--keep", help="keep the work folder here")
    ap.add_argument("--inside", action="store_true", help=argparse.SUPPRESS)
    a = ap.parse_args()
    if a.list:
        print("\n".join(COMMANDS))
        return 0
    if a.command not in COMMANDS:
        ap.error("COMMAND: one of " + ", ".join(COMMANDS))
    ci = os.environ.get("CI") == "true"
    # Re-run inside a private mount namespace, so the tmpfs disappears with the process.
    if not a.inside and os.geteuid() == 0 and shutil.which("unshare"):
        r = subprocess.run(["unshare", "-m", "--propagation", "private", sys.executable, os.path.abspath(__file__),
                            "--inside"] + sys.argv[1:])
        if r.returncode != 125:  # 125: unshare itself could not start
            return r.returncode
    js = os.path.abspath(a.exe)
    w = os.path.abspath(a.keep) if a.keep else tempfile.mkdtemp(prefix="jointsynth_full_disk_")
    os.makedirs(w, exist_ok=True)
    try:
        make_fixtures(js, os.path.abspath(a.scenes), w)
        disk = None
        if a.inside:
            mount = os.path.join(w, "disk")
            os.makedirs(mount, exist_ok=True)
            candidate = TmpfsDisk(mount)
            try:
                candidate.prepare(PAGE * 16, PAGE * 16)
                disk = candidate
            except OSError as e:
                print("full_disk: no tmpfs (%s); using the file size limit" % e)
        if disk is None:
            try:
                resource.setrlimit(resource.RLIMIT_FSIZE, resource.getrlimit(resource.RLIMIT_FSIZE))
                disk = FileSizeLimit(os.path.join(w, "limited"))
            except (ValueError, OSError) as e:
                print("full_disk: neither a tmpfs nor a file size limit can be set up: %s" % e)
                return 1 if ci else SKIP
        print("full_disk %s: %s" % (a.command, type(disk).__name__))
        problems = []
        runs = 0
        for command in COMMANDS[a.command]:
            ref_o = os.path.join(w, "reference")
            shutil.rmtree(ref_o, ignore_errors=True)
            os.makedirs(ref_o)
            r = run(js, command, w, ref_o)
            if r is None or r.returncode != 0:
                problems.append("reference run of %r failed: %s" % (command, r and r.stderr.strip()))
                continue
            reference = files_under(ref_o)
            for rel in reference:
                why = complete(os.path.join(ref_o, rel))
                if why:
                    problems.append("reference %s of %r: %s (the checker is wrong)" % (rel, command, why))
            total = sum(reference.values()) + PAGE * len(reference)
            size = (total // PAGE + 64) * PAGE
            outcomes = {0: 0, 1: 0}
            for free in free_levels(total):
                o, preexec = disk.prepare(size, free)
                r = run(js, command, w, o, preexec)
                runs += 1
                label = "%r with %d bytes free" % (command.split()[0] + " ... " + command.split()[-1], free)
                problems += check_run(r, o, reference, label)
                if r is not None and r.returncode in outcomes:
                    outcomes[r.returncode] += 1
                disk.cleanup()
            print("  %s: %d files, %d bytes; on a full disk %d exited 0, %d exited 1" %
                  (command[:60], len(reference), sum(reference.values()), outcomes[0], outcomes[1]))
        for p in problems:
            print("FAIL " + p)
        print("full_disk %s: %d runs, %d problems" % (a.command, runs, len(problems)))
        return 1 if problems else 0
    finally:
        if not a.keep:
            subprocess.run(["umount", os.path.join(w, "disk")], capture_output=True)
            shutil.rmtree(w, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
