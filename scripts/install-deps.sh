#!/usr/bin/env bash
# Installs every Debian 12 package modalbench needs to build, test and run,
# and the npm packages of the external engines' drivers (engines/*/ with a
# package-lock.json: `npm ci`, the versions the lock file pins). Idempotent:
# packages already present are left as they are. Run as root (or through
# sudo) on a fresh Debian 12 machine.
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
# The external engines' drivers run in Node 18 or later, installed with npm
# (Debian's nodejs and npm); a Node already on PATH (e.g. NodeSource's, whose
# nodejs package carries its own npm) is used as it is.
node_major=$(node --version 2>/dev/null | sed -n 's/^v\([0-9]*\).*/\1/p' || true)
if [ -z "$node_major" ] || [ "$node_major" -lt 18 ] || ! command -v npm >/dev/null 2>&1; then
  packages+=(nodejs npm)
fi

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
  echo "install-deps.sh: all ${#packages[@]} Debian packages already installed"
else
  echo "install-deps.sh: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# The drivers' npm packages, in each engine's folder, as the user who asked
# for them (not root, under sudo), so that the tree stays theirs.
root=$(cd "$(dirname "$0")/.." && pwd)
as_user=()
if [ -n "${SUDO_USER:-}" ] && [ "${SUDO_USER}" != root ]; then as_user=(sudo -u "$SUDO_USER" -H); fi
for lock in "$root"/engines/*/package-lock.json; do
  [ -e "$lock" ] || continue
  folder=$(dirname "$lock")
  if "${as_user[@]}" node "$root/cmake/check-node-packages.mjs" "$folder" >/dev/null 2>&1; then
    continue
  fi
  echo "install-deps.sh: npm ci in ${folder#"$root"/}"
  (cd "$folder" && "${as_user[@]}" npm ci --no-audit --no-fund --loglevel=error)
done
