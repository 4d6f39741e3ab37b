#!/usr/bin/env bash
# Rewrites the render test's baseline frame (tests/data/render_partition_320x240.png) and the viewer
# test's (tests/data/viewer_state_480x360.png) from the run the tests make, drawn as the tests draw
# them (tests/render/render_test.cpp, tests/gui/viewer_test.cpp). Only on purpose: a test run never
# writes its own baseline, or it would compare a picture with itself. Look at the new pictures
# before committing them.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
source "$root/scripts/setup.sh"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$build/apps/quicksand" -j 1 run "$root/tests/data/tiny_pore.toml" -o "$work/run" --overwrite > /dev/null
"$build/apps/quicksand" render "$work/run" --field partition --size 320x240 --clip y -o "$work/frames"
cp "$work/frames/partition_step_0000000200.png" "$root/tests/data/render_partition_320x240.png"
echo "update_render_baseline.sh: wrote tests/data/render_partition_320x240.png"
# The viewer's headless view of a stored state (tests/gui/viewer_test.cpp) on the same run.
"$build/apps/quicksand" view "$work/run" --state "$root/tests/data/viewer_state.json" --size 480x360 \
  --screenshot "$root/tests/data/viewer_state_480x360.png"
echo "update_render_baseline.sh: wrote tests/data/viewer_state_480x360.png"
