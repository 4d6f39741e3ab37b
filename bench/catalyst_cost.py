#!/usr/bin/env python3
"""The cost of ParaView Catalyst in situ (docs/catalyst.md): `quicksand run` of
bench/catalyst_scene.toml without Catalyst and with examples/catalyst/stress_and_frame.py every k
steps (the central box's stress alone, and with a frame), interleaved round by round; prints the
median run-loop seconds (run.json's timing) of each and its ratio to the run without.

  bench/catalyst_cost.py QUICKSAND PLUGIN [--every 100 1000] [--rounds 3] [--work DIR]

Runs under xvfb-run (the frames need an X display).
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
SCENE = os.path.join(HERE, "catalyst_scene.toml")
SCRIPT = os.path.join(HERE, "..", "examples", "catalyst", "stress_and_frame.py")


def run_once(args, out, every, frames):
    command = ["xvfb-run", "-a", args.quicksand, "-j", "1", "run", SCENE, "-o", out, "--overwrite"]
    env = dict(os.environ, QUICKSAND_PLUGIN=args.plugin, QUICKSAND_CATALYST_OUT=os.path.join(out, "catalyst"),
               QUICKSAND_CATALYST_FRAMES="1" if frames else "0")
    if every:
        command += ["--catalyst", SCRIPT, "--catalyst-every", str(every)]
    done = subprocess.run(command, capture_output=True, text=True, env=env)
    if done.returncode != 0:
        sys.exit(f"catalyst_cost: {' '.join(command)} exited {done.returncode}:\n{done.stderr[-2000:]}")
    with open(os.path.join(out, "run.json")) as f:
        return json.load(f)["timing"]["seconds"]


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("quicksand")
    parser.add_argument("plugin")
    parser.add_argument("--every", type=int, nargs="+", default=[100, 1000])
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--work", default=None)
    args = parser.parse_args()
    work = args.work or tempfile.mkdtemp(prefix="quicksand-catalyst-cost-")
    variants = [("without Catalyst", 0, False)]
    for k in args.every:
        variants += [(f"every {k} steps, stress", k, False), (f"every {k} steps, stress + frame", k, True)]
    seconds = {name: [] for name, _, _ in variants}
    for r in range(args.rounds):
        order = variants if r % 2 == 0 else variants[::-1]
        for name, every, frames in order:
            seconds[name].append(run_once(args, os.path.join(work, f"run_{every}_{int(frames)}"), every, frames))
    base = statistics.median(seconds["without Catalyst"])
    for name, _, _ in variants:
        m = statistics.median(seconds[name])
        print(f"{name}: {m:.3f} s (median of {args.rounds}: {', '.join(f'{s:.3f}' for s in seconds[name])}), "
              f"{m / base:.3f} x without")


if __name__ == "__main__":
    main()
