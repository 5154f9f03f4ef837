#!/usr/bin/env python3
"""A mutation fuzzer for the workflow's manifest reader (tools/workflow/scripts/manifest.py), which is
Python and so out of libFuzzer's reach (ctest: fuzz_manifest, label unit).

    manifest_fuzz.py [RUNS] [SEED]

From seed manifests (good and bad), RUNS inputs (default 20000) are made by byte and line mutations
with a fixed seed (default 1: the same inputs every run), each read by parse_manifest. What it
promises: it returns rows or raises ManifestError, never another exception; an error is one line
`FILE:LINE: column: message` (or `FILE: column: message`) with LINE within the file; returned rows
have valid subjects (not '.' or '..'), a side, and paths that are existing regular files.
"""
import os
import random
import re
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "tools", "workflow", "scripts"))
import manifest  # noqa: E402

SEEDS = [
    b"subject,fixed,moving,side,fixed_kinematics,moving_kinematics,scene\n"
    b"s01,calc.stl,talus.stl,right,c.csv,t.csv,\ns02,labels.nii.gz:1,labels.nii.gz:3,left,,,\n",
    b"subject,side,scene\nbarrel42,right,s.toml\nbarrel55,left,s.toml\n",
    b"\xef\xbb\xbfsubject,side,scene\r\n\"a\",right,\"s.toml\"\r\n",
    b"subject,fixed,moving,side\n..,calc.stl,talus.stl,right\n",
    b"subject,fixed,moving,side\na,${D}/calc.stl,$D/talus.stl,left\n",
]
TOKENS = [b",", b"\n", b"\r", b"\"", b"\0", b"..", b".", b"/", b":", b"${", b"}", b"$", b"\xff", b"\xef\xbb\xbf",
          b"right", b"left", b"subject", b"side", b"scene", b"calc.stl", b"s.toml", b"labels.nii.gz:", b"65536",
          b"folder.stl", b"missing.stl", b" ", b"\t", b"x" * 70]
LINE = re.compile(r"^(.*manifest\.csv)(?::(\d+))?: (\w+): (.+)$")


def mutate(rng, data):
    data = bytearray(data)
    for _ in range(rng.randint(1, 4)):
        op = rng.randrange(5)
        at = rng.randint(0, len(data))
        if op == 0 and data:
            del data[min(at, len(data) - 1)]
        elif op == 1:
            data[at:at] = rng.choice(TOKENS)
        elif op == 2 and data:
            data[min(at, len(data) - 1)] = rng.randrange(256)
        elif op == 3:
            lines = bytes(data).split(b"\n")
            if len(lines) > 1:
                i, j = rng.randrange(len(lines)), rng.randrange(len(lines))
                lines.insert(j, lines[i])
                data = bytearray(b"\n".join(lines))
        else:
            other = rng.choice(SEEDS)
            cut = rng.randint(0, len(other))
            data = data[:at] + bytearray(other[cut:])
    return bytes(data)


def main():
    runs = int(sys.argv[1]) if len(sys.argv) > 1 else 20000
    rng = random.Random(int(sys.argv[2]) if len(sys.argv) > 2 else 1)
    d = tempfile.mkdtemp(prefix="jointsynth_manifest_fuzz_")
    for name in ("calc.stl", "talus.stl", "c.csv", "t.csv", "s.toml", "labels.nii.gz"):
        open(os.path.join(d, name), "w").close()
    os.mkdir(os.path.join(d, "folder.stl"))
    path = os.path.join(d, "manifest.csv")
    env = {"D": d}
    outcomes = {"rows": 0, "error": 0}
    for n in range(runs):
        data = mutate(rng, rng.choice(SEEDS)) if n >= len(SEEDS) else SEEDS[n]
        try:
            rows = manifest.parse_manifest(data, path, env)
        except manifest.ManifestError as e:
            text = str(e)
            m = LINE.match(text)
            if "\n" in text or not m or (m.group(2) and int(m.group(2)) > data.count(b"\n") + 2):
                print("fuzz_manifest: a malformed error for %r: %r" % (data, text))
                return 1
            outcomes["error"] += 1
            continue
        except Exception as e:  # noqa: BLE001 - any other exception is the finding
            print("fuzz_manifest: %s for input %r" % (type(e).__name__, data))
            raise
        for s, row in rows.items():
            ok = manifest.SUBJECT.match(s) and s not in (".", "..") and row["side"] in ("right", "left")
            for k in manifest.PATH_COLUMNS:
                if row[k]:
                    f = row[k].rsplit(":", 1)[0] if k in ("fixed", "moving") and not os.path.isfile(row[k]) else row[k]
                    ok = ok and os.path.isfile(f)
            if not ok:
                print("fuzz_manifest: a bad row %r from input %r" % (row, data))
                return 1
        outcomes["rows"] += 1
    print("fuzz_manifest: %d inputs, %d read, %d refused with a one-line error" % (runs, outcomes["rows"], outcomes["error"]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
