#!/usr/bin/env bash
# Installs every Debian package ftasim needs to build, test, render and plot: the one list, in one place.
set -euo pipefail

# Later issues only add to this list. Grouped by what needs them.
PACKAGES=(
  # toolchain
  g++ make cmake ninja-build pkg-config git ca-certificates
  # assembly/: math and analysis
  libeigen3-dev coinor-libclp-dev coinor-libcbc-dev
  # engine/: physics and threading (Bullet double precision via pkg-config bullet-float64)
  libbullet-dev libtbb-dev zlib1g-dev
  # planning/: OMPL and the Boost libraries its link line names (PITFALLS.md)
  libompl-dev libboost-serialization-dev libboost-filesystem-dev libboost-system-dev
  # tools/: command line, scenario files, outputs
  libyaml-cpp-dev libcli11-dev nlohmann-json3-dev libfmt-dev libpng-dev
  # tools/batch/: Boost.Math (header-only) for the batch statistics' quantiles
  libboost-dev
  # renderer: headless EGL on Mesa's llvmpipe
  libegl-dev libegl-mesa0 libgl1-mesa-dri libgles-dev libopengl-dev
  # renderer: the overlay's text (FreeType and the DejaVu Sans Mono font)
  libfreetype-dev fonts-dejavu-core
  # render --out x.mp4: the ffmpeg program (H.264 through libx264), fed raw frames on a pipe; ffprobe checks them in tests
  ffmpeg
  # tests and benchmarks (MuJoCo is the benchmark baseline)
  libgtest-dev libgmock-dev libbenchmark-dev libmujoco-dev
  # plotting scripts
  python3 python3-numpy python3-matplotlib python3-scipy
)

missing=()
for p in "${PACKAGES[@]}"; do
  # dpkg-query prints "install ok installed" only for a fully installed package.
  status=$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null || true)
  [ "$status" = "install ok installed" ] || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0

echo "tools/deps.sh: installing ${missing[*]}"
SUDO=""
[ "$(id -u)" = 0 ] || SUDO="sudo"
install() {
  $SUDO env DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends "${missing[@]}"
}
# A fresh machine has no package lists: update once when the install cannot find a package.
if ! install; then
  $SUDO env DEBIAN_FRONTEND=noninteractive apt-get update
  install
fi
