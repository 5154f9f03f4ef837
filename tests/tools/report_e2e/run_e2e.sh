#!/bin/sh
# ctest entry of the report's browser test: run_e2e.sh OUT_DIR JOINTSYNTH_BINARY SCENE.
# Skips (exit 77) without node, /usr/bin/chromium or the npm package playwright-core, which it installs
# into OUT_DIR from the studio test's package-lock.json without the network (npm ci --offline).
set -u
here=$(cd "$(dirname "$0")" && pwd)
lock_dir="$here/../studio_e2e"
out=$1
bin=$2
scene=$3
command -v node >/dev/null 2>&1 || { echo "skipped: node not found"; exit 77; }
command -v npm >/dev/null 2>&1 || { echo "skipped: npm not found"; exit 77; }
[ -x /usr/bin/chromium ] || { echo "skipped: /usr/bin/chromium not found (apt-get install chromium)"; exit 77; }
mkdir -p "$out"
if ! cmp -s "$lock_dir/package-lock.json" "$out/package-lock.json" || [ ! -d "$out/node_modules/playwright-core" ]; then
  cp "$lock_dir/package.json" "$lock_dir/package-lock.json" "$out/"
  if ! (cd "$out" && npm ci --offline --no-audit --no-fund >npm.log 2>&1); then
    echo "skipped: playwright-core is not in the npm cache; run 'npm ci' once in tests/tools/studio_e2e with network"
    cat "$out/npm.log"
    exit 77
  fi
fi
exec node "$here/report_e2e.mjs" --jointsynth "$bin" --scene "$scene" --modules "$out/node_modules" --out "$out/artefacts"
