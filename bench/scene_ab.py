#!/usr/bin/env python3
"""Time two scenes side by side with one quicksand binary: a model option against its baseline
(or one scene with two binaries: a change against its baseline, --quicksand-b).

Both scenes shear the same compressed sample (`--from RUN`), alternating round by round (the order
swaps each round) so that machine noise hits both alike. Prints, per scene, the median wall seconds
of the shear stage (run.json's timing), its steps and dt, and the ratio of the medians (B / A:
below 1 B is faster) with the ratio of the fastest runs (see ab_compare.py for why both).

  bench/scene_ab.py QUICKSAND SCENE_A SCENE_B --from RUN [--rounds 3] [--threads 1] [--work DIR]
                    [--quicksand-b QUICKSAND_B] [--ranks K]

--quicksand-b: B runs with this binary (SCENE_B may then be SCENE_A); --ranks K: each run on K MPI
ranks (`mpiexec -n K --oversubscribe`), --threads a rank.

e.g. the wall cells in parts (the default) against wall_cells = "layer" on the quick loose sample:
  bench/scene_ab.py build/apps/quicksand scenes/quick/loose.toml LAYER.toml --from runs/loose
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile


def run_once(args, quicksand, scene, out):
    command = [quicksand, "-j", str(args.threads), "run", scene, "-o", out, "--from", args.sample, "--overwrite"]
    if args.ranks > 1:
        command = ["mpiexec", "-n", str(args.ranks), "--oversubscribe"] + command
    done = subprocess.run(command, capture_output=True, text=True)
    if done.returncode != 0:
        sys.exit(f"scene_ab: {' '.join(command)} exited {done.returncode}:\n{done.stderr[-2000:]}")
    with open(os.path.join(out, "run.json")) as f:
        record = json.load(f)
    return record["timing"]["seconds"], record["outcome"]["steps"], record["run"]["dt"]


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("quicksand")
    parser.add_argument("scene_a")
    parser.add_argument("scene_b")
    parser.add_argument("--from", dest="sample", required=True, help="the compressed sample's run directory")
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--work", default=None, help="folder for the runs (default: a temporary one)")
    parser.add_argument("--quicksand-b", default=None, help="the binary B runs with (default: QUICKSAND)")
    parser.add_argument("--ranks", type=int, default=1, help="MPI ranks a run")
    args = parser.parse_args()
    work = args.work or tempfile.mkdtemp(prefix="quicksand-scene-ab-")
    runs = {"A": [], "B": []}
    info = {}
    for r in range(args.rounds):
        order = ["A", "B"] if r % 2 == 0 else ["B", "A"]
        for which in order:
            scene = args.scene_a if which == "A" else args.scene_b
            binary = args.quicksand_b if which == "B" and args.quicksand_b else args.quicksand
            seconds, steps, dt = run_once(args, binary, scene, os.path.join(work, which))
            runs[which].append(seconds)
            info[which] = (steps, dt)
            print(f"round {r + 1} {which}: {seconds:.2f} s ({steps} steps, dt {dt:.4e} s)", flush=True)
    med = {k: statistics.median(v) for k, v in runs.items()}
    for which, scene in (("A", args.scene_a), ("B", args.scene_b)):
        steps, dt = info[which]
        print(f"{which} {scene}: median {med[which]:.2f} s of {args.rounds} ({' '.join(f'{s:.2f}' for s in runs[which])}), "
              f"{steps} steps, dt {dt:.4e} s")
    print(f"B / A: median ratio {med['B'] / med['A']:.3f}, fastest runs {min(runs['B']) / min(runs['A']):.3f}, "
          f"steps {info['B'][0] / info['A'][0]:.3f}")


if __name__ == "__main__":
    main()
