#!/usr/bin/env bash
# Every test: set up, build, run the whole GoogleTest suite through CTest.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
source "$root/scripts/setup.sh"
cd "$build"
ctest --output-on-failure -j "$(nproc)" --timeout 900
