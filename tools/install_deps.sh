#!/usr/bin/env bash
# Installs everything jointsynth needs to build, test and render, so that no test skips. Idempotent;
# run as root on Debian 12 (bookworm). Debian packages come from Debian's archive; the browser test's
# one npm package (tests/tools/studio_e2e/package-lock.json) comes from the npm registry (`npm ci`).
set -euo pipefail

packages=(
  # toolchain
  build-essential cmake ninja-build pkg-config git python3
  # the fuzz targets (tests/fuzz: libFuzzer, AddressSanitizer, UBSan)
  clang libclang-rt-dev
  # Python packages the tests use (reading our VTK exports back: VTK's readers, and numpy, which
  # tests/tools/vtk_read_export.py imports and python3-vtk9 only recommends)
  python3-vtk9 python3-numpy
  # tests and benchmarks
  libgtest-dev libgmock-dev libbenchmark-dev
  # the design card: Bullet (double build), Eigen, FCL, libccd, OSMesa
  libbullet-dev libeigen3-dev libfcl-dev libccd-dev libosmesa6-dev
  # files: images, scene files, JSON, volumes (ITK), compression
  libpng-dev zlib1g-dev libtomlplusplus-dev nlohmann-json3-dev libcli11-dev libinsighttoolkit5-dev
  # animation and plots
  libgif-dev libavcodec-dev libavformat-dev libavutil-dev libswscale-dev libplplot-dev plplot-driver-cairo
  # the animation's caption: a real font through FreeType (bridge/render)
  fonts-dejavu-core libfreetype-dev
  # the export tests read .vtp/.ply with VTK's own readers (tests/tools/vtk_read_export.py)
  python3-vtk9
  # the segmentation studio
  libcpp-httplib-dev
  # the Python module (tools/python: pybind11 over the libraries) and its tests (pytest; the
  # documentation's worked example plots with matplotlib); the .deb's Depends (cpack: dpkg-shlibdeps,
  # which needs file)
  pybind11-dev python3-dev python3-pytest python3-matplotlib dpkg-dev file
  # the studio's browser test (tests/tools/studio_e2e, Playwright with /usr/bin/chromium)
  chromium
  # cohort studies (tools/workflow) and the single-node Slurm of the `cluster` test (tests/cluster)
  snakemake slurm-wlm munge
  # the documentation site (mkdocs.yml, docs/; ctest docs_build)
  mkdocs
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
# Node.js for the browser test: Debian's nodejs and npm unless a node (e.g. NodeSource's, which
# bundles npm and conflicts with Debian's npm package) is already there.
command -v node >/dev/null 2>&1 || missing+=(nodejs)
command -v npm >/dev/null 2>&1 || missing+=(npm)
if [ ${#missing[@]} -eq 0 ]; then
  echo "install_deps: all ${#packages[@]} packages already installed"
else
  if [ "$(id -u)" -ne 0 ]; then
    SUDO=sudo
  else
    SUDO=
  fi
  echo "install_deps: installing ${missing[*]}"
  # A fresh machine's unattended upgrades may hold the dpkg lock for a while: wait for it.
  lock_wait=(-o DPkg::Lock::Timeout=900)
  $SUDO apt-get "${lock_wait[@]}" update -qq
  # Installing slurm-wlm and munge must not start their system services (the cluster test starts its
  # own daemons on localhost): a policy-rc.d that refuses service starts is put in place for the install
  # when the machine has none.
  policy=/usr/sbin/policy-rc.d
  if [ ! -e "$policy" ]; then
    printf '#!/bin/sh\nexit 101\n' | $SUDO tee "$policy" >/dev/null && $SUDO chmod 0755 "$policy"
    trap '$SUDO rm -f "$policy"' EXIT
  fi
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get "${lock_wait[@]}" install -y -qq --no-install-recommends "${missing[@]}"
fi

# The browser test's npm package (playwright-core, locked), into the npm cache and
# tests/tools/studio_e2e/node_modules; run_e2e.sh installs it from that cache without the network.
# Without the registry this is a warning, but under CI=true (where the test must not skip) an error.
e2e_dir="$(cd "$(dirname "$0")/../tests/tools/studio_e2e" && pwd)"
node_major=$(node -p 'process.versions.node.split(".")[0]' 2>/dev/null || echo 0)
if [ "$node_major" -lt 20 ]; then
  echo "install_deps: warning: node $(node --version 2>/dev/null || echo '<none>') is older than playwright-core's node >= 20"
fi
if (cd "$e2e_dir" && npm ci --no-audit --no-fund --loglevel=error); then
  echo "install_deps: npm ci in tests/tools/studio_e2e: playwright-core $(node -p 'require("'"$e2e_dir"'/node_modules/playwright-core/package.json").version')"
elif [ "${CI:-}" = "true" ]; then
  echo "install_deps: npm ci in $e2e_dir failed (the npm registry is needed once)" >&2
  exit 1
else
  echo "install_deps: warning: npm ci in $e2e_dir failed; the browser test (ctest -L e2e) will skip"
fi
