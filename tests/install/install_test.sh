#!/usr/bin/env bash
# `cmake --install BUILD --prefix P` (cmake/Install.cmake) into a temporary prefix, then, from a folder
# outside the source and build trees and with nothing of theirs on any path:
#  - the installed CLI runs the installed bundled scene;
#  - Debian's python3 imports the installed module (not the build tree's) and simulates with it;
#  - the module's folder is one that Debian's python3 searches for both /usr/local and /usr
#    (site.getsitepackages()), so that a real install needs no PYTHONPATH;
#  - no installed binary carries a RUNPATH into the build tree.
# Usage: install_test.sh BUILD_DIR PYTHON3
set -euo pipefail
build=$(cd "$1" && pwd)
python=$2
source_dir=$(cd "$(dirname "$0")/../.." && pwd)
prefix=$(mktemp -d /tmp/jointsynth-install-XXXXXX)
trap 'rm -rf "$prefix"' EXIT
fail() { echo "install_test: $*" >&2; exit 1; }

cmake --install "$build" --prefix "$prefix" >"$prefix.log" 2>&1 || { cat "$prefix.log"; rm -f "$prefix.log"; fail "cmake --install failed"; }
rm -f "$prefix.log"
pyver=$("$python" -c 'import sys; print(f"{sys.version_info[0]}.{sys.version_info[1]}")')
site="lib/python$pyver/dist-packages"
for f in bin/jointsynth "$site/jointsynth/__init__.py" "$site/jointsynth/__init__.pyi" "$site/jointsynth/py.typed" \
         share/jointsynth/scenes/two_cubes.toml share/doc/jointsynth/README.md; do
  [ -e "$prefix/$f" ] || fail "not installed: $f"
done
ls "$prefix/$site"/jointsynth/_jointsynth.cpython-*.so >/dev/null || fail "not installed: the extension module"
for elf in "$prefix/bin/jointsynth" "$prefix/$site"/jointsynth/_jointsynth*.so; do
  if readelf -d "$elf" | grep -E 'R(UN)?PATH' | grep -qE "$build|$source_dir"; then
    fail "$elf has a RUNPATH into the build or source tree"
  fi
done

work="$prefix/work"
mkdir -p "$work"
cd "$work"
clean_env=(env -i "PATH=/usr/bin:/bin" "HOME=$work" "LANG=C.UTF-8")
"${clean_env[@]}" "$prefix/bin/jointsynth" --version | grep -q '^jointsynth ' || fail "jointsynth --version"
"${clean_env[@]}" "$prefix/bin/jointsynth" simulate "$prefix/share/jointsynth/scenes/two_cubes.toml" --out run \
  --no-report --quiet || fail "the installed CLI could not simulate the installed scene"
[ "$(wc -l < run/path.csv)" -eq 6 ] || fail "run/path.csv: expected a header and 5 steps"

"${clean_env[@]}" "PYTHONPATH=$prefix/$site" "$python" - "$prefix" "$site" <<'PY' || fail "python3 could not use the installed module"
import sys
from pathlib import Path
prefix, site = Path(sys.argv[1]), sys.argv[2]
import jointsynth
assert Path(jointsynth.__file__).resolve().is_relative_to((prefix / site).resolve()), jointsynth.__file__
scene = jointsynth.Scene.load(prefix / "share/jointsynth/scenes/two_cubes.toml")
run = scene.simulate(threads=1)
assert run.path.shape == (5,) and run.transforms.shape[1:] == (4, 4)
assert jointsynth.read_run("run").path.shape == (5,)
import site as site_module
searched = set(site_module.getsitepackages())
for install_prefix in ("/usr/local", "/usr"):
    assert f"{install_prefix}/{site}" in searched, (install_prefix, sorted(searched))
print(f"install_test: jointsynth {jointsynth.__version__} from {jointsynth.__file__}")
PY
echo "install_test: the installed CLI and module work from $work"
