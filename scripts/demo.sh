#!/usr/bin/env bash
# The main job on the small default scene: set up, build, run the paper's loose sample at quick size
# (compression, then undrained shear to eps_z = 1%), plot it, render its last snapshot, and say
# what came out.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
source "$root/scripts/setup.sh"
scene=${1:-$root/scenes/quick/loose.toml}
out=${2:-$root/runs/demo}
"$build/apps/quicksand" run "$scene" -o "$out" --overwrite
"$build/apps/quicksand" plot "$out" -o "$out/plots"
# The last snapshot as a picture (under xvfb-run when there is no X display).
"$build/apps/quicksand" render "$out" -o "$out/frames"
/usr/bin/python3 - "$out" <<'PY'
import csv, json, os, sys
out = sys.argv[1]
d = json.load(open(os.path.join(out, 'run.json')))
rows = list(csv.DictReader(open(os.path.join(out, 'series.csv'))))
col = lambda k: [float(r[k]) for r in rows]
p_eff, p, u_b, cn, eps_z = col('p_eff'), col('p'), col('u_b'), col('cn'), col('eps_z')
print("what it shows: %d grains sheared to eps_z = %.2f%% (%s). Effective mean stress p' %.0f Pa at the "
      "start, peak %.0f Pa, lowest %.0f Pa (%.0f%% of the peak); bulk pore pressure up to %.0f%% of the "
      "total mean stress; coordination number %.2f -> lowest %.2f. Liquefied: %s."
      % (d['grains']['count'], 100 * eps_z[-1], d['outcome']['status'], p_eff[0], max(p_eff), min(p_eff),
         100 * min(p_eff) / max(p_eff), 100 * max(u / q for u, q in zip(u_b, p)), cn[0], min(cn),
         'yes' if min(p_eff) < 0.1 * max(p_eff) else 'no'))
print("see: %s/plots/*.png (q-p', p' and q, Cn, eps_v against eps_z), %s/frames/, %s/run.pvd in ParaView"
      % (out, out, out))
PY
