#!/usr/bin/env bash
# `cpack -G DEB` (cmake/Install.cmake): builds the package from BUILD into a temporary folder, then
#  - its control file: name, version, architecture, and Depends that hold python3 (this build's
#    minor version), python3-numpy and the packages of what is loaded at run time (OSMesa, FFmpeg);
#  - its contents: the CLI, the module where Debian's python3 finds it, the scenes and the docs;
#  - every library an ELF file in it needs directly (readelf: NEEDED) belongs to a package that Depends
#    names, and every library ldd shows (what those load in turn) to a package in Depends or in what
#    those packages depend on, recursively; none is missing;
#  - as root: `dpkg -i` installs it, the CLI and `python3 -c "import jointsynth"` work from /tmp, and
#    `dpkg -r` removes it again. Not root: skipped (exit 77), except under CI=true, where it fails.
# Usage: package_test.sh BUILD_DIR PYTHON3
set -euo pipefail
build=$(cd "$1" && pwd)
python=$2
work=$(mktemp -d /tmp/jointsynth-package-XXXXXX)
installed_here=0
cleanup() {
  if [ "$installed_here" = 1 ]; then dpkg -r jointsynth >/dev/null 2>&1 || true; fi
  rm -rf "$work"
}
trap cleanup EXIT
fail() { echo "package_test: $*" >&2; exit 1; }

(cd "$build" && cpack -G DEB -B "$work" >"$work/cpack.log" 2>&1) || { cat "$work/cpack.log"; fail "cpack -G DEB failed"; }
deb=$(ls "$work"/jointsynth_*.deb 2>/dev/null | head -n1)
[ -n "$deb" ] || { cat "$work/cpack.log"; fail "no jointsynth_*.deb in $work"; }
echo "package_test: $(basename "$deb"), $(du -h "$deb" | cut -f1)"

field() { dpkg-deb -f "$deb" "$1"; }
[ "$(field Package)" = jointsynth ] || fail "Package: $(field Package)"
[ -n "$(field Version)" ] || fail "no Version"
[ "$(field Architecture)" = "$(dpkg --print-architecture)" ] || fail "Architecture: $(field Architecture)"
depends=$(field Depends)
echo "package_test: Depends: $depends"
pyver=$("$python" -c 'import sys; print(f"{sys.version_info[0]}.{sys.version_info[1]}")')
for needed in "python3 (>= $pyver)" python3-numpy libc6 libosmesa6 plplot-driver-cairo; do
  case ", $depends," in *", $needed"*) ;; *) fail "Depends lacks $needed" ;; esac
done
contents=$(dpkg-deb -c "$deb" | awk '{print $6}')
for f in ./usr/bin/jointsynth "./usr/lib/python$pyver/dist-packages/jointsynth/__init__.py" \
         ./usr/share/jointsynth/scenes/two_cubes.toml ./usr/share/doc/jointsynth/README.md; do
  grep -qxF "$f" <<<"$contents" || fail "not in the package: $f"
done
grep -qE "^\./usr/lib/python$pyver/dist-packages/jointsynth/_jointsynth\.cpython-.*\.so$" <<<"$contents" ||
  fail "the extension module is not in the package"

dpkg-deb -x "$deb" "$work/root"
"$python" - "$work/root" "$depends" <<'PY' || fail "the Depends do not cover the libraries"
# The libraries of every ELF file in the package against Depends: one dpkg-query for the owners of all
# libraries, one for every installed package's dependencies (Provides included, for virtual names).
import os, re, subprocess, sys
root, depends = sys.argv[1], sys.argv[2]

def names(field):
    return {re.sub(r"\(.*?\)|:.*", "", alt).strip() for part in field.split(",") for alt in part.split("|")} - {""}

declared = names(depends)
status = subprocess.run(["dpkg-query", "-W", "-f=${Package}\t${Provides}\t${Depends}, ${Pre-Depends}\n"],
                        capture_output=True, text=True).stdout
needs, provides = {}, {}
for line in status.splitlines():
    package, provided, deps = line.split("\t")
    needs[package] = names(deps)
    for virtual in names(provided):
        provides.setdefault(virtual, set()).add(package)
closure, frontier = set(), set(declared)
while frontier:
    p = frontier.pop()
    if p in closure:
        continue
    closure.add(p)
    frontier |= needs.get(p, set()) | provides.get(p, set())

elves = {}
for folder, _, files in os.walk(root):
    for f in files:
        path = os.path.join(folder, f)
        with open(path, "rb") as fh:
            if fh.read(4) != b"\x7fELF":
                continue
        needed = set(re.findall(r"\(NEEDED\).*\[(.+)\]", subprocess.run(["readelf", "-d", path], capture_output=True,
                                                                    text=True).stdout))
        ldd = subprocess.run(["ldd", path], capture_output=True, text=True).stdout
        if "not found" in ldd:
            sys.exit(f"package_test: {path}: {[l.strip() for l in ldd.splitlines() if 'not found' in l]}")
        libs = re.findall(r"=> (/\S+)", ldd) + re.findall(r"^\s+(/\S+) \(", ldd, re.M)
        elves[path] = (needed, sorted(set(libs)))
if len(elves) < 2:
    sys.exit(f"package_test: expected the CLI and the module among the ELF files, found {len(elves)}")

# dpkg records each file under the path it shipped it at: on a merged-/usr system /lib/... for what ldd
# finds as /usr/lib/..., and the SONAME link rather than its target.
def candidates(lib):
    real = os.path.realpath(lib)
    out = []
    for p in (lib, real):
        out += [p, p[4:] if p.startswith("/usr/") else "/usr" + p]
    return out
all_candidates = sorted({c for _, libs in elves.values() for lib in libs for c in candidates(lib)})
search = subprocess.run(["dpkg-query", "-S", *all_candidates], capture_output=True, text=True).stdout
owner_of_path = {}
for line in search.splitlines():
    owner, _, path = line.partition(": ")
    for p in path.split(", "):
        owner_of_path[p.strip()] = owner.split(":")[0].split(",")[0].strip()
problems = []
for elf, (needed, libs) in elves.items():
    for lib in libs:
        owner = next((owner_of_path[c] for c in candidates(lib) if c in owner_of_path), None)
        if owner is None:
            problems.append(f"{elf}: {lib} belongs to no package")
        elif os.path.basename(lib) in needed and owner not in declared:
            problems.append(f"{elf} needs {lib} of {owner}, which Depends does not name")
        elif owner not in closure:
            problems.append(f"{elf} loads {lib} of {owner}, which nothing in Depends brings")
for p in problems:
    print(f"package_test: {p}", file=sys.stderr)
print(f"package_test: the {sum(len(l) for _, l in elves.values())} libraries of {len(elves)} ELF files: "
      f"each needed one in Depends, each other one brought by it ({len(closure)} packages)")
sys.exit(1 if problems else 0)
PY

if [ "$(id -u)" -ne 0 ]; then
  if [ "${CI:-}" = true ]; then fail "dpkg -i needs root (CI=true: nothing may skip)"; fi
  echo "package_test: not root: dpkg -i skipped"
  exit 77
fi
if dpkg-query -W -f='${Status}' jointsynth 2>/dev/null | grep -q "install ok installed"; then
  if [ "${CI:-}" = true ]; then fail "a jointsynth package is installed already"; fi
  echo "package_test: a jointsynth package is installed already: dpkg -i skipped, it is left alone"
  exit 77
fi
# dpkg's lock may be held by an apt-get of another job for a while.
for attempt in $(seq 1 60); do
  if dpkg -i "$deb" >"$work/dpkg.log" 2>&1; then installed_here=1; break; fi
  grep -q "lock" "$work/dpkg.log" || { cat "$work/dpkg.log"; installed_here=1; fail "dpkg -i failed"; }
  sleep 5
done
[ "$installed_here" = 1 ] || fail "dpkg -i: the dpkg lock stayed held"
cd /tmp
/usr/bin/jointsynth --version | grep -q '^jointsynth ' || fail "/usr/bin/jointsynth --version"
env -i PATH=/usr/bin:/bin "$python" -c "
import jointsynth, pathlib
assert str(pathlib.Path(jointsynth.__file__).resolve()).startswith('/usr/lib/python'), jointsynth.__file__
scene = jointsynth.Scene.load('/usr/share/jointsynth/scenes/two_cubes.toml')
assert scene.simulate(threads=1).path.shape == (5,)
print('package_test: import jointsynth ->', jointsynth.__file__)
" || fail "python3 -c 'import jointsynth' after dpkg -i"
dpkg -r jointsynth >/dev/null || fail "dpkg -r jointsynth"
installed_here=0
[ ! -e /usr/bin/jointsynth ] || fail "dpkg -r left /usr/bin/jointsynth"
echo "package_test: dpkg -i installed it, the CLI and the module worked, dpkg -r removed it"
