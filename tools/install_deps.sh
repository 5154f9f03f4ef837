#!/usr/bin/env bash
# Installs every Debian package jointsynth needs to build, test and render. Idempotent; run as root
# on Debian 12 (bookworm). Nothing is downloaded from anywhere but Debian's archive.
set -euo pipefail

packages=(
  # toolchain
  build-essential cmake ninja-build pkg-config git python3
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
  # the export tests read .vtp/.ply with VTK's own readers (tests/sim/run/vtk_reader_check.py)
  python3-vtk9
  # the segmentation studio
  libcpp-httplib-dev
  # the studio's browser test (tests/tools/studio_e2e, Playwright with /usr/bin/chromium)
  chromium
  # cohort studies (tools/workflow) and the single-node Slurm of the `cluster` test (tests/cluster)
  snakemake slurm-wlm munge
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install_deps: all ${#packages[@]} packages already installed"
  exit 0
fi
if [ "$(id -u)" -ne 0 ]; then
  SUDO=sudo
else
  SUDO=
fi
echo "install_deps: installing ${missing[*]}"
$SUDO apt-get update -qq
# Installing slurm-wlm and munge must not start their system services (the cluster test starts its
# own daemons on localhost): a policy-rc.d that refuses service starts is put in place for the install
# when the machine has none.
policy=/usr/sbin/policy-rc.d
if [ ! -e "$policy" ]; then
  printf '#!/bin/sh\nexit 101\n' | $SUDO tee "$policy" >/dev/null && $SUDO chmod 0755 "$policy"
  trap '$SUDO rm -f "$policy"' EXIT
fi
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
