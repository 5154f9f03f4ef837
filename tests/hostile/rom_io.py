#!/usr/bin/env python3
"""A range-of-motion map's I/O is linear in its nodes (ctest: rom_io_linear, label hostile).

    rom_io.py JOINTSYNTH_EXE [--keep DIR]

On a screw phantom (phantom-joint, barrel, 1 mm voxels) it maps the same roll x yaw range at two
densities, 10 x 10 = 100 nodes and 40 x 25 = 1,000 nodes, and counts the bytes each `rom` process
passed to write(2) (the kernel's wchar in /proc/PID/io, read when the process has exited and before
it is reaped). A map's files grow by a row, a journal line and a constant-size state per node, so
the 1,000-node map must write at most 15 times the bytes of the 100-node one (10 times plus the
outputs that do not grow with the nodes; a map that rewrote its tables per node would write about
100 times as much).
"""
import argparse
import os
import shutil
import subprocess
import sys
import tempfile
import time

GRIDS = {100: ("roll=-5:4:1", "yaw=-5:4:1"), 1000: ("roll=-5:4.75:0.25", "yaw=-5:4.6:0.4")}
MAX_RATIO = 15.0


def written_bytes(args):
    """(bytes written, seconds, returncode) of one process."""
    t0 = time.time()
    p = subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    os.waitid(os.P_PID, p.pid, os.WEXITED | os.WNOWAIT)  # exited, not yet reaped: /proc/PID/io is there
    io = dict(line.split(": ") for line in open("/proc/%d/io" % p.pid).read().splitlines())
    err = p.stderr.read().decode(errors="replace")
    p.wait()
    if p.returncode != 0:
        raise SystemExit("rom_io: %s failed (%d): %s" % (" ".join(args), p.returncode, err))
    return int(io["wchar"]), time.time() - t0


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("exe")
    ap.add_argument("--keep")
    a = ap.parse_args()
    js = os.path.abspath(a.exe)
    w = os.path.abspath(a.keep) if a.keep else tempfile.mkdtemp(prefix="jointsynth_rom_io_")
    os.makedirs(w, exist_ok=True)
    try:
        r = subprocess.run([js, "phantom-joint", "--kind", "barrel", "--inclination-deg", "42", "--deviation-deg", "16",
                            "--voxel-mm", "1.0", "--out", os.path.join(w, "phantom"), "--force"],
                           capture_output=True, text=True)
        if r.returncode != 0:
            raise SystemExit("rom_io: phantom-joint failed: " + r.stderr)
        scene = os.path.join(w, "phantom", "scene.toml")
        measured = {}
        for nodes, (g0, g1) in GRIDS.items():
            out = os.path.join(w, "rom_%d" % nodes)
            shutil.rmtree(out, ignore_errors=True)
            b, s = written_bytes([js, "rom", scene, "--grid", g0, "--grid", g1, "--out", out, "--quiet", "--threads", "2"])
            measured[nodes] = b
            print("rom_io: %4d nodes (--grid %s --grid %s): %9d bytes written, %.1f s" % (nodes, g0, g1, b, s))
        ratio = measured[1000] / measured[100]
        print("rom_io: 1,000 nodes wrote %.2fx the bytes of 100 (at most %.0fx)" % (ratio, MAX_RATIO))
        return 0 if ratio <= MAX_RATIO else 1
    finally:
        if not a.keep:
            shutil.rmtree(w, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
