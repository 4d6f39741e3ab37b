#!/usr/bin/env bash
# Installs the Debian packages Quicksand needs (only the missing ones; needs root for that), then
# configures and builds it in build/ on ParaView's SDK (docs/architecture.md, "Build routes").
# Sourced by demo.sh and test.sh; BUILD_DIR overrides build/.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${BUILD_DIR:-$root/build}

mapfile -t wanted < <(grep -vE '^\s*(#|$)' "$root/scripts/packages.txt")
missing=()
for p in "${wanted[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${#missing[@]} Debian packages: ${missing[*]}"
  if [ "$(id -u)" -ne 0 ]; then
    echo "setup: installing packages needs root: run this script as root (or: sudo apt-get install ${missing[*]})" >&2
    exit 1
  fi
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -q
  apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

jobs=$(nproc)
# Route 1: everything VTK on ParaView 5.11's SDK (QUICKSAND_CMAKE_ARGS=-DQUICKSAND_WITH_PARAVIEW=OFF
# builds without VTK).
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DQUICKSAND_WITH_PARAVIEW=ON \
  ${QUICKSAND_CMAKE_ARGS:-} >/dev/null
# CGAL's translation unit needs about 1 GB of compiler memory: plenty here, but not per core.
cmake --build "$build" -j "$jobs"
