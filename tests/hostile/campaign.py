#!/usr/bin/env python3
"""The hostile-input campaign of issue 13, re-measurable at any time (ctest: hostile_campaign).

    campaign.py JOINTSYNTH_EXE SCENES_DIR [--keep DIR] [--only CATEGORY[,CATEGORY]] [--list]

Each case is one line of CASES below:

    category | name | command | expected exit | expected message fragment | paths that must not exist

- command: a bash command line; {js} is the jointsynth executable, {w} the work folder (fixtures
  are made there first), {scenes} the bundled scenes folder; `py:NAME` runs the Python check NAME
  (the studio's socket-level cases) instead.
- expected exit: an integer; the case fails on any other exit code, on a timeout (a hang), or on a
  death by a signal (a crash).
- expected fragment: must occur in stderr+stdout (empty: not checked); for an expected failure
  (exit 1) stderr must also be a single line.
- must not exist: comma-separated paths (relative to {w}) that must be absent afterwards (no partial
  output, no empty output folder). Besides, no `.tmp-` temporary may be left anywhere under {w}.

At the end it prints a table category x verdict (pass, crash, hang, exit, message, partial) and
exits 1 if any case did not pass.
"""
import argparse
import collections
import http.client
import os
import shutil
import socket
import struct
import subprocess
import sys
import tempfile
import threading
import time

# category | name | command | exit | fragment | must not exist
CASES = r"""
default-path | simulate robust scene with report | {js} simulate {w}/default.toml --out {w}/run --threads 2 --quiet | 0 | | 
default-path | report files written | test -s {w}/run/animation.mp4 -a -s {w}/run/index.html -a -s {w}/run/poster.png | 0 | |
default-path | render run (gif) | {js} render {w}/run --format gif --size 160x120 --out {w}/run.gif | 0 | |
default-path | render scene at a pose | {js} render {w}/default.toml --pose 0,0,0,0,0,0 --format png --size 160x120 --out {w}/pose.png | 0 | |
default-path | export vtp | {js} export {w}/run --format vtp --out {w}/export_vtp | 0 | |
default-path | export stl | {js} export {w}/run --format stl --out {w}/export_stl | 0 | |
default-path | no animation debris in run | test -z "$(ls -A {w}/run | grep tmp-)" | 0 | |
bombs | box 100000^3 | {js} scene {w}/bomb_box.toml | 1 | body[1].shape: a grid of 100000 x 100000 x 100000 voxels has 100000 along x, more than the cap of 65536 |
bombs | box 3000^3 | {js} scene {w}/bomb_box3000.toml | 1 | more than the cap of 268435456 (2^28) voxels |
bombs | box 1000^3 | {js} scene {w}/bomb_box1000.toml | 1 | = 1e+09 voxels is more than the cap of 268435456 |
bombs | lattice bomb | {js} scene {w}/bomb_lattice.toml | 1 | body[1].lattice: a grid of 2e+06 x 2e+06 x 2e+06 voxels |
bombs | sphere 1e12 | {js} scene {w}/bomb_sphere.toml | 1 | body[1].shape: a grid of 1e+12 |
bombs | phantom-joint --voxel-mm 0.001 | {js} phantom-joint --kind barrel --inclination-deg 40 --deviation-deg 10 --voxel-mm 0.001 --out {w}/pj_bomb | 1 | voxel_mm: a voxel of 0.001 mm makes a grid of | pj_bomb/labels.nii.gz
bombs | exhaustive 10^6 x 10^6 | {js} scene {w}/bomb_grid.toml | 1 | exhaustive: a grid of 1000000 x 1000000 = 1e+12 poses per step is more than the cap |
bombs | exhaustive 10^5 passes | {js} scene {w}/grid_1e5.toml | 0 | |
bombs | CT-sized lattice passes | {js} scene {w}/lattice_ct.toml | 0 | |
hangs | accuracy_mm 1e-300 | {js} scene {w}/accuracy.toml | 1 | contact_volume.accuracy_mm: expected a number of mm in [1e-6, 10], got 1e-300 |
hangs | scene /dev/zero | {js} scene /dev/zero | 1 | /dev/zero: is not a regular file (a device, FIFO or socket); expected a scene file |
hangs | scene FIFO | {js} scene {w}/fifo.toml | 1 | is not a regular file (a device, FIFO or socket) |
hangs | scene over 1 MiB | {js} scene {w}/big.toml | 1 | more than the cap of 1 MiB for a scene file |
hangs | mesh /dev/zero | {js} voxelize {w}/zero.stl {w}/v_dev.nii --voxel-mm 1 | 1 | is not a regular file (a device, FIFO or socket); expected a mesh file | v_dev.nii
hangs | segment script /dev/zero | {js} segment {w}/ph.nii.gz --script /dev/zero --out {w}/seg_dev.nii | 1 | is not a regular file | seg_dev.nii
overflow | maximum_mm 1e9 | {js} scene {w}/maximum.toml | 1 | contact_volume.maximum_mm: expected a number of mm in (0, 1000], got 1e+09 |
overflow | step_mm -1e-9 | {js} scene {w}/step.toml | 1 | contact_volume.step_mm: expected a non-zero number of mm with 1e-4 <= |step_mm| <= 1000 |
overflow | steps over the cap | {js} scene {w}/steps.toml | 1 | makes 10000000 V0 search steps; expected at most 1000000 |
nan-spacing | resample NaN spacing | {js} resample {w}/nan.nii {w}/nan_out.nii | 1 | pixdim: pixdim[1] (the voxel spacing along x) must be a finite non-zero number, got nan | nan_out.nii
nan-spacing | reformat NaN spacing | {js} reformat {w}/nan.nii {w}/nan_out.mha --axes y,x,z | 1 | pixdim | nan_out.mha
nan-spacing | resample inf origin | {js} resample {w}/inf_origin.nii {w}/inf_out.nii | 1 | qoffset_x: must be finite | inf_out.nii
nan-spacing | resample NaN MetaImage spacing | {js} resample {w}/nan.mhd {w}/nan_mhd_out.nii | 1 | nan.mhd: ElementSpacing: must be finite numbers, got "nan 1 1" | nan_mhd_out.nii
threads | validate --threads 0 | {js} validate --threads 0 | 1 | --threads: expected 1 … 256 worker threads, got 0 |
threads | validate --threads -1 | {js} validate --threads -1 | 1 | --threads: expected 1 … 256 worker threads, got -1 |
threads | validate --threads 100000 | {js} validate --threads 100000 | 1 | --threads: expected 1 … 256 worker threads, got 100000 |
threads | simulate --threads 0 | {js} simulate {w}/default.toml --out {w}/run_t0 --threads 0 | 1 | --threads: expected 1 … 256 | run_t0
threads | compare --threads 300 | {js} compare {w}/default.toml --out {w}/cmp_t --threads 300 | 1 | --threads: expected 1 … 256 | cmp_t
threads | render --threads 0 | {js} render {w}/run --threads 0 --out {w}/r_t0.gif --format gif | 1 | --threads: expected 1 … 256 | r_t0.gif
threads | voxelize --threads -1 | {js} voxelize {w}/cube.stl {w}/vt.nii --voxel-mm 1 --threads -1 | 1 | --threads: expected 1 … 256 | vt.nii
lying-writes | phantom under ulimit -f | ulimit -f 64; {js} phantom {w}/lw_phantom.nii | 1 | write failed | lw_phantom.nii
lying-writes | phantom .nii.gz under ulimit -f | ulimit -f 16; {js} phantom {w}/lw_phantom.nii.gz | 1 | write failed | lw_phantom.nii.gz
lying-writes | resample to .nii under ulimit -f | ulimit -f 64; {js} resample {w}/ph.nii.gz {w}/lw_res.nii --voxel-mm 0.625 | 1 | write failed | lw_res.nii
lying-writes | reformat to .mha under ulimit -f | ulimit -f 16; {js} reformat {w}/ph.nii.gz {w}/lw_ref.mha --axes y,x,z | 1 | write failed | lw_ref.mha
lying-writes | voxelize under ulimit -f | ulimit -f 1; {js} voxelize {w}/cube.stl {w}/lw_vox.nii --voxel-mm 0.05 | 1 | write failed | lw_vox.nii
lying-writes | segment --out x.nii under ulimit -f | ulimit -f 64; {js} segment {w}/ph.nii.gz --script {w}/ops.toml --out {w}/lw_seg.nii | 1 | write failed | lw_seg.nii
lying-writes | phantom-joint under ulimit -f | ulimit -f 1; {js} phantom-joint --kind barrel --inclination-deg 40 --deviation-deg 10 --out {w}/lw_pj | 1 | write failed | lw_pj/labels.nii.gz
silent-wrong | NIfTI with short data | {js} resample {w}/short.nii {w}/short_out.nii | 1 | dim: the data is cut short: the header announces | short_out.nii
silent-wrong | NIfTI with corrupt magic | {js} resample {w}/magic.nii {w}/magic_out.nii | 1 | magic: expected "n+1" | magic_out.nii
silent-wrong | resample --voxel-mm 0 | {js} resample {w}/ph.nii.gz {w}/vox0.nii --voxel-mm 0 | 1 | --voxel-mm: must be a finite number > 0 mm | vox0.nii
silent-wrong | phantom --noise-sigma 1e308 | {js} phantom {w}/noise.nii --noise-sigma 1e308 | 1 | --noise-sigma: expected a finite sigma 0 … 1e6 | noise.nii
silent-wrong | slice of an inf volume | {js} slice {w}/inf.nii --plane axial --index 0 --out {w}/inf.png | 1 | voxel (0, 0, 0) holds inf; expected finite values | inf.png
silent-wrong | segment of an inf volume | {js} segment {w}/inf.nii --script {w}/ops_small.toml --out {w}/inf_seg.nii | 1 | voxel (0, 0, 0) holds inf; expected finite values | inf_seg.nii
silent-wrong | phantom X --labels-out X | {js} phantom {w}/same.nii --labels-out {w}/same.nii | 1 | --labels-out: is the same file as the volume OUT | same.nii
silent-wrong | phantom --seed -1 | {js} phantom {w}/seed.nii --seed -1 | 1 | --seed: expected an integer >= 0, got -1 | seed.nii
silent-wrong | phantom-joint --seed -1 | {js} phantom-joint --kind barrel --inclination-deg 40 --deviation-deg 10 --seed -1 --out {w}/pj_seed | 1 | --seed: expected an integer >= 0, got -1 | pj_seed
silent-wrong | simulate --max-steps -5 | {js} simulate {w}/default.toml --out {w}/run_ms --max-steps -5 | 1 | --max-steps: expected an integer >= 0, or -1 for all steps | run_ms
silent-wrong | resume with state cut mid-word | cp -r {w}/run {w}/run_cut && truncate -s -7 {w}/run_cut/state.txt && {js} simulate {w}/default.toml --out {w}/run_cut --resume --no-report | 1 | state.txt: cut short (no final newline); rerun with --force instead of --resume |
silent-wrong | resume with arbitrary text | cp -r {w}/run {w}/run_txt && echo hello > {w}/run_txt/state.txt && {js} simulate {w}/default.toml --out {w}/run_txt --resume --no-report | 1 | state.txt:1: not a jointsynth run state |
silent-wrong | resume with an edited state | cp -r {w}/run {w}/run_ed && sed -i '2s/ 1 / 0 /' {w}/run_ed/state.txt && {js} simulate {w}/default.toml --out {w}/run_ed --resume --no-report | 1 | checksum mismatch |
silent-wrong | resume with a v1 state says --force | cp -r {w}/run {w}/run_v1 && printf '# jointsynth run state v1\n' > {w}/run_v1/state.txt && {js} simulate {w}/default.toml --out {w}/run_v1 --resume --no-report | 1 | rerun with --force |
silent-wrong | resume of an intact run | cp -r {w}/run {w}/run_ok && {js} simulate {w}/default.toml --out {w}/run_ok --resume --no-report --quiet | 0 | resuming |
studio | second studio on the same port fails | py:studio_second_bind | 0 | |
studio | half-open connections do not stall requests | py:studio_half_open | 0 | |
studio | 40 parallel large slices all served | py:studio_parallel_slices | 0 | |
studio | foreign Origin is named | py:studio_foreign_origin | 0 | |
messages | scene of a directory | {js} scene /tmp | 1 | /tmp: is a directory, not a scene file |
messages | NRRD header error names the field | {js} resample {w}/bad_sizes.nrrd {w}/nrrd_out.nii | 1 | sizes: expected 3 sizes (the dimension), got 2 | nrrd_out.nii
messages | NIfTI header error names the field | {js} resample {w}/bad_dim.nii {w}/dim_out.nii | 1 | dim: dim[1] must be >= 1 | dim_out.nii
messages | slice --out DIR | mkdir -p {w}/slice_dir && {js} slice {w}/ph.nii.gz --plane axial --index 3 --out {w}/slice_dir --force | 1 | is a directory; expected the path of a file |
messages | plot --width -5 leaves no folder | {js} plot {w}/run --width -5 --out {w}/plot_bad | 1 | --width: expected 100 … 8000, got -5 | plot_bad
messages | render --size 100000x100000 leaves no folder | {js} render {w}/run --size 100000x100000 --format png --out {w}/frames_bad | 1 | --size: expected an image size within 1..8192 | frames_bad
"""

TIMEOUT_S = 120


def parse_cases():
    """Fields are separated by " | "; the command may itself hold " | " (a shell pipe), so the
    exit code is found as the last field, from the right, that is an integer."""
    cases = []
    for line in CASES.strip().splitlines():
        line = line.rstrip()
        if line.endswith(" |"):
            line += " "
        parts = [p.strip() for p in (line + " ").split(" | ")]
        code_at = max(i for i in range(3, len(parts)) if parts[i].lstrip("-").isdigit())
        tail = [t.strip().strip("|").strip() for t in parts[code_at + 1:]] + ["", ""]
        cases.append(dict(category=parts[0], name=parts[1], command=" | ".join(parts[2:code_at]),
                          code=int(parts[code_at]), fragment=tail[0].strip(),
                          absent=[a for a in tail[1].split(",") if a.strip()]))
    return cases


# ---------------------------------------------------------------------------------------------------
# Fixtures.

def nifti_bytes(dims, values, pixdim=(1.0, 1.0, 1.0), qoffset=(0.0, 0.0, 0.0), magic=b"n+1\0", dim1=None):
    """A float32 NIfTI-1 single file written from the header layout (nifti1.h)."""
    h = bytearray(352)
    struct.pack_into("<i", h, 0, 348)
    d = [3, dims[0] if dim1 is None else dim1, dims[1], dims[2], 1, 1, 1, 1]
    struct.pack_into("<8h", h, 40, *d)
    struct.pack_into("<hh", h, 70, 16, 32)  # float32
    struct.pack_into("<8f", h, 76, 1.0, pixdim[0], pixdim[1], pixdim[2], 1, 1, 1, 1)
    struct.pack_into("<f", h, 108, 352.0)
    struct.pack_into("<f", h, 112, 1.0)
    h[123] = 2
    struct.pack_into("<hh", h, 252, 1, 0)  # qform_code 1
    struct.pack_into("<6f", h, 256, 0, 0, 0, *qoffset)
    h[344:348] = magic
    return bytes(h) + struct.pack("<%df" % len(values), *values)


def make_fixtures(js, w, scenes):
    def write(name, text, mode="w"):
        with open(os.path.join(w, name), mode) as f:
            f.write(text)

    base = open(os.path.join(scenes, "cube_over_sphere.toml")).read()
    default = base.replace('method = "thesis"\n', "").replace("to = 12.0", "to = 1.6")
    write("default.toml", default)
    # The moving body's shape line, replaced by the bombs.
    moving_shape = None
    for line in default.splitlines():
        if line.strip().startswith("shape") and "box" in line:
            moving_shape = line
    if moving_shape is None:
        raise SystemExit("campaign: cube_over_sphere.toml has no box shape line")

    def with_shape(text):
        return default.replace(moving_shape, text)

    write("bomb_box.toml", with_shape("shape = { box = [100000, 100000, 100000] }"))
    write("bomb_box3000.toml", with_shape("shape = { box = [3000, 3000, 3000] }"))
    write("bomb_box1000.toml", with_shape("shape = { box = [1000, 1000, 1000] }"))
    write("bomb_sphere.toml", with_shape("shape = { sphere = 1e12 }"))
    write("bomb_lattice.toml", with_shape(moving_shape + "\nlattice = [2000000, 2000000, 2000000]"))
    write("lattice_ct.toml", with_shape(moving_shape + "\nlattice = [512, 512, 400]"))
    no_grid = default[:default.index("[exhaustive]")] if "[exhaustive]" in default else default
    write("bomb_grid.toml", no_grid + "\n[exhaustive]\nroll = { min = -5, max = 5, samples = 1000000 }\n"
          "yaw = { min = -5, max = 5, samples = 1000000 }\n")
    write("grid_1e5.toml", no_grid + "\n[exhaustive]\nroll = { min = -5, max = 5, samples = 100 }\n"
          "yaw = { min = -5, max = 5, samples = 1000 }\n")

    def strip_key(text, key):
        return "\n".join(l for l in text.splitlines() if not l.strip().startswith(key + " ")) + "\n"

    d0 = strip_key(strip_key(strip_key(default, "accuracy_mm"), "maximum_mm"), "step_mm")
    cv = (lambda lines: d0.replace("[contact_volume]", "[contact_volume]\n" + lines, 1)
          if "[contact_volume]" in d0 else d0 + "\n[contact_volume]\n" + lines)
    write("accuracy.toml", cv("accuracy_mm = 1e-300\n"))
    write("maximum.toml", cv("maximum_mm = 1e9\n"))
    write("step.toml", cv("step_mm = -1e-9\n"))
    write("steps.toml", cv("step_mm = -1e-4\nmaximum_mm = 1000\n"))
    write("big.toml", default + "# " + "x" * (1 << 20) + "\n")
    os.mkfifo(os.path.join(w, "fifo.toml"))
    os.symlink("/dev/zero", os.path.join(w, "zero.stl"))

    # Volumes.
    r = subprocess.run([js, "phantom", os.path.join(w, "ph.nii.gz")], capture_output=True, text=True)
    if r.returncode != 0:
        raise SystemExit("campaign: fixture phantom failed: " + r.stderr)
    vals = [float(v % 7) for v in range(4 * 3 * 2)]
    write("nan.nii", nifti_bytes((4, 3, 2), vals, pixdim=(float("nan"), 1, 1)), "wb")
    write("inf_origin.nii", nifti_bytes((4, 3, 2), vals, qoffset=(float("inf"), 0, 0)), "wb")
    write("short.nii", nifti_bytes((4, 3, 2), vals)[:-10], "wb")
    write("magic.nii", nifti_bytes((4, 3, 2), vals, magic=b"xyz\0"), "wb")
    write("bad_dim.nii", nifti_bytes((4, 3, 2), vals, dim1=-4), "wb")
    write("inf.nii", nifti_bytes((4, 3, 2), [float("inf")] + vals[1:]), "wb")
    write("v.raw", struct.pack("<24f", *vals), "wb")
    write("nan.mhd", "ObjectType = Image\nNDims = 3\nBinaryData = True\nBinaryDataByteOrderMSB = False\n"
          "ElementSpacing = nan 1 1\nDimSize = 4 3 2\nElementType = MET_FLOAT\nElementDataFile = v.raw\n")
    write("bad_sizes.nrrd", "NRRD0004\ntype: float\ndimension: 3\nsizes: 4 3\nencoding: raw\n\n" + "\0" * 96)
    write("ops_small.toml", 'version = 1\n[[op]]\ntool = "paint"\nplane = "axial"\nseed = [1, 1, 0]\nstructure = 1\n')
    write("ops.toml", 'version = 1\n[[op]]\ntool = "paint"\nplane = "axial"\nseed = [60, 60, 20]\nstructure = 1\n')
    # A closed cube mesh (ASCII STL, 12 triangles), 10 mm.
    v = [(x, y, z) for x in (0, 10) for y in (0, 10) for z in (0, 10)]
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    stl = "solid cube\n"
    for a, b, c, d in quads:
        for t in ((a, b, c), (a, c, d)):
            stl += " facet normal 0 0 0\n  outer loop\n"
            for i in t:
                stl += "   vertex %g %g %g\n" % v[i]
            stl += "  endloop\n endfacet\n"
    write("cube.stl", stl + "endsolid cube\n")


# ---------------------------------------------------------------------------------------------------
# The studio's socket-level cases.

class Studio:
    def __init__(self, js, w, port=0):
        self.port = port or free_port()
        self.proc = subprocess.Popen([js, "studio", os.path.join(w, "ph.nii.gz"), "--port", str(self.port), "--out",
                                      os.path.join(w, "studio_%d.seg.nrrd" % self.port), "--force"],
                                     stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        deadline = time.time() + 30
        while time.time() < deadline:
            if self.proc.poll() is not None:
                raise RuntimeError("studio exited early: " + self.proc.stderr.read())
            try:
                socket.create_connection(("127.0.0.1", self.port), timeout=0.5).close()
                return
            except OSError:
                time.sleep(0.1)
        raise RuntimeError("studio did not start")

    def request(self, method, path, body=None, headers=None, timeout=10):
        c = http.client.HTTPConnection("127.0.0.1", self.port, timeout=timeout)
        h = {"Host": "127.0.0.1:%d" % self.port}
        h.update(headers or {})
        c.request(method, path, body=body, headers=h)
        r = c.getresponse()
        data = r.read()
        c.close()
        return r.status, data

    def stop(self):
        self.proc.terminate()
        try:
            self.proc.wait(10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()


def free_port():
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    return port


def studio_second_bind(js, w):
    first = Studio(js, w)
    try:
        r = subprocess.run([js, "studio", os.path.join(w, "ph.nii.gz"), "--port", str(first.port), "--out",
                            os.path.join(w, "second.seg.nrrd"), "--force"], capture_output=True, text=True, timeout=30)
        if r.returncode != 1 or "in use" not in r.stderr:
            return "exit", "second studio: exit %d, stderr %r" % (r.returncode, r.stderr.strip())
        return "pass", ""
    except subprocess.TimeoutExpired:
        return "hang", "the second studio bound the same port and served"
    finally:
        first.stop()


def studio_half_open(js, w):
    s = Studio(js, w)
    socks = []
    try:
        for _ in range(12):
            k = socket.create_connection(("127.0.0.1", s.port))
            k.sendall(b"GET /api/info HTTP/1.1\r\nHost: 127.0.0.1:%d\r\n" % s.port)  # never finished
            socks.append(k)
        t0 = time.time()
        status, _ = s.request("GET", "/api/info", timeout=20)
        dt = time.time() - t0
        if status != 200:
            return "exit", "status %d" % status
        if dt > 4:
            return "hang", "a request behind 12 half-open connections took %.1f s" % dt
        return "pass", "%.2f s" % dt
    finally:
        for k in socks:
            k.close()
        s.stop()


def studio_parallel_slices(js, w):
    s = Studio(js, w)
    results = []

    def one(i):
        try:
            status, data = s.request("GET", "/api/slice?plane=axial&index=%d&width=2048" % (i % 40), timeout=60)
            results.append(status == 200 and data[:4] == b"\x89PNG")
        except Exception:  # noqa: BLE001 - a timeout is a failed request
            results.append(False)

    try:
        threads = [threading.Thread(target=one, args=(i,)) for i in range(40)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        bad = results.count(False)
        return ("pass", "") if bad == 0 else ("hang", "%d of 40 slice requests failed or timed out" % bad)
    finally:
        s.stop()


def studio_foreign_origin(js, w):
    s = Studio(js, w)
    try:
        status, data = s.request("POST", "/api/undo", body="{}", headers={"Origin": "http://evil.example",
                                                                          "Content-Type": "application/json"})
        text = data.decode(errors="replace")
        if status != 403 or "http://evil.example" not in text or "Origin" not in text:
            return "message", "status %d, body %s" % (status, text)
        return "pass", ""
    finally:
        s.stop()


PY_CASES = {f.__name__: f for f in (studio_second_bind, studio_half_open, studio_parallel_slices,
                                    studio_foreign_origin)}


# ---------------------------------------------------------------------------------------------------

def temporaries(w):
    found = []
    for root, dirs, files in os.walk(w):
        for n in files + dirs:
            if ".tmp-" in n:
                found.append(os.path.relpath(os.path.join(root, n), w))
    return found


def run_case(case, js, w, scenes):
    if case["command"].startswith("py:"):
        try:
            return PY_CASES[case["command"][3:]](js, w)
        except Exception as e:  # noqa: BLE001
            return "crash", "check raised: %r" % e
    command = case["command"].format(js=js, w=w, scenes=scenes)
    try:
        r = subprocess.run(["bash", "-c", command], capture_output=True, text=True, timeout=TIMEOUT_S, cwd=w)
    except subprocess.TimeoutExpired:
        return "hang", "no exit within %d s" % TIMEOUT_S
    out = (r.stderr or "") + (r.stdout or "")
    if r.returncode < 0 or r.returncode >= 128 or "internal error" in out or "terminate called" in out:
        return "crash", "exit %d: %s" % (r.returncode, out.strip()[-300:])
    if r.returncode != case["code"]:
        return "exit", "exit %d, expected %d: %s" % (r.returncode, case["code"], out.strip()[-300:])
    if case["fragment"] and case["fragment"] not in out:
        return "message", "missing %r in: %s" % (case["fragment"], out.strip()[-300:])
    if case["code"] == 1 and len(r.stderr.strip().splitlines()) != 1:
        return "message", "stderr is not one line: %r" % r.stderr
    left = [a for a in case["absent"] if os.path.lexists(os.path.join(w, a))]
    left += temporaries(w)
    if left:
        return "partial", "left behind: " + ", ".join(left)
    return "pass", ""


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("exe")
    ap.add_argument("scenes")
    ap.add_argument("--keep", help="work in this folder and keep it")
    ap.add_argument("--only", help="comma-separated categories")
    ap.add_argument("--list", action="store_true", help="list the cases and exit")
    args = ap.parse_args()
    cases = parse_cases()
    if args.list:
        for c in cases:
            print("%-13s %s" % (c["category"], c["name"]))
        return 0
    if args.only:
        keep = set(args.only.split(","))
        cases = [c for c in cases if c["category"] in keep or c["category"] == "default-path"]
    js = os.path.abspath(args.exe)
    w = os.path.abspath(args.keep) if args.keep else tempfile.mkdtemp(prefix="jointsynth_hostile_")
    if args.keep:
        shutil.rmtree(w, ignore_errors=True)
        os.makedirs(w)
    make_fixtures(js, w, os.path.abspath(args.scenes))
    table = collections.OrderedDict()
    verdicts = ["pass", "crash", "hang", "exit", "message", "partial"]
    failed = 0
    for c in cases:
        t0 = time.time()
        verdict, detail = run_case(c, js, w, os.path.abspath(args.scenes))
        table.setdefault(c["category"], collections.Counter())[verdict] += 1
        failed += verdict != "pass"
        print("%-7s %-13s %-48s %5.1fs %s" % (verdict.upper(), c["category"], c["name"], time.time() - t0,
                                             detail if verdict != "pass" else ""), flush=True)
    print()
    print("| category | " + " | ".join(verdicts) + " |")
    print("|---|" + "---|" * len(verdicts))
    total = collections.Counter()
    for cat, counts in table.items():
        total.update(counts)
        print("| %s | " % cat + " | ".join(str(counts[v]) for v in verdicts) + " |")
    print("| **all** | " + " | ".join(str(total[v]) for v in verdicts) + " |")
    print("\nhostile campaign: %d cases, %d passed, %d failed" % (len(cases), total["pass"], failed))
    if not args.keep:
        shutil.rmtree(w, ignore_errors=True)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
