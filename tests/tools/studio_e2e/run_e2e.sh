#!/bin/sh
# ctest entry of the studio's browser test: run_e2e.sh OUT_DIR JOINTSYNTH_BINARY.
# Skips (exit 77) without node, /usr/bin/chromium or the npm package playwright-core, which it installs
# into OUT_DIR from package-lock.json without the network (npm ci --offline, from the npm cache that
# tools/install_deps.sh fills). Under CI=true a missing piece is a failure (exit 1), not a skip.
set -u
here=$(cd "$(dirname "$0")" && pwd)
out=$1
bin=$2
skip_status=77
if [ "${CI:-}" = "true" ]; then skip_status=1; fi
skip() {
  if [ "$skip_status" -eq 77 ]; then echo "skipped: $1"; else echo "FAILED: $1 (CI=true: the browser test must run)"; fi
  exit "$skip_status"
}
command -v node >/dev/null 2>&1 || skip "node not found (tools/install_deps.sh)"
command -v npm >/dev/null 2>&1 || skip "npm not found (tools/install_deps.sh)"
[ -x /usr/bin/chromium ] || skip "/usr/bin/chromium not found (apt-get install chromium)"
mkdir -p "$out"
if ! cmp -s "$here/package-lock.json" "$out/package-lock.json" || [ ! -d "$out/node_modules/playwright-core" ]; then
  cp "$here/package.json" "$here/package-lock.json" "$out/"
  if ! (cd "$out" && npm ci --offline --no-audit --no-fund >npm.log 2>&1); then
    cat "$out/npm.log"
    skip "playwright-core is not in the npm cache; run tools/install_deps.sh (npm ci in tests/tools/studio_e2e) once with network"
  fi
fi
exec node "$here/studio_e2e.mjs" --jointsynth "$bin" --modules "$out/node_modules" --out "$out/artefacts"
