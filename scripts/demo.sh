#!/usr/bin/env bash
# The main job on the small default scene: set up, build, run, and say what came out.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
source "$root/scripts/setup.sh"
scene=${1:-$root/scenes/quick/compress.toml}
out=${2:-$root/runs/demo}
"$build/apps/quicksand" run "$scene" -o "$out" --overwrite
# The last snapshot as a picture (under xvfb-run when there is no X display).
"$build/apps/quicksand" render "$out" -o "$out/frames"
python3 - "$out" <<'PY'
import json, sys
d = json.load(open(sys.argv[1] + '/run.json'))
f = d['final']
print('what it shows: %d grains after %d steps (%s); wall stresses %s Pa; coordination number %.2f (%.2f without rattlers); '
      'unbalanced force ratio %.1e; kinetic/elastic energy %.1e'
      % (d['grains']['count'], d['outcome']['steps'], d['outcome']['status'],
         ', '.join('%.0f' % s for s in f['wall_stress']), f['coordination'], f['mechanical_coordination'], f['unbalanced_force_ratio'],
         f['kinetic_energy'] / max(f['elastic_energy'], 1e-300)))
PY
