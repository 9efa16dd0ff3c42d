#!/usr/bin/env bash
# Installs every Debian 12 package modalbench needs to build, test and run.
# Idempotent: packages already present are left as they are. Run as root
# (or through sudo) on a fresh Debian 12 machine.
set -euo pipefail

packages=(
  # toolchain
  build-essential cmake ninja-build pkg-config git clang-format
  # core libraries
  libeigen3-dev   # dense linear algebra, the generalised eigenproblem
  libboost-dev    # Boost.Odeint (header-only) for the nonlinear reference
  libcli11-dev    # command-line parsing
  nlohmann-json3-dev
  libtomlplusplus-dev  # scenario files
  libfmt-dev
  libmd4c-html0-dev libmd4c-dev  # the report's model.html (md4c-html.pc; its header)
  # tests and timing
  libgtest-dev libbenchmark-dev
  libbenchmark-tools python3-scipy  # Google Benchmark's compare.py, and what it imports
  python3   # the worked example of docs/results-format.md (no other module), run by the tests
  # physics engines (adapters under engines/)
  libmujoco-dev libqhull-dev   # mujocoConfig.cmake needs libqhull-dev's headers
  libsimbody-dev
  libode-dev
  libbullet-dev
  libdart-dev
  libbox2d-dev
  libchipmunk-dev  # Chipmunk 7 (cpFloat double); no CMake config or pkg-config
  # the report: gnuplot draws its figures (with the DejaVu font they name);
  # its test renders the page in headless Chromium
  gnuplot-nox fonts-dejavu-core
  chromium
)

if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null 2>&1; then
    exec sudo -E bash "$0" "$@"
  fi
  echo "install-deps.sh: must run as root (apt-get install); sudo not found" >&2
  exit 1
fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed'; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps.sh: all ${#packages[@]} packages already installed"
  exit 0
fi

echo "install-deps.sh: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq --no-install-recommends "${missing[@]}"
