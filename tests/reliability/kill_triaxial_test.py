#!/usr/bin/env python3
"""SIGKILL at random moments of a triaxial run, across its stage switch, then --restart from the
newest checkpoint: the continued run's two stages equal the uninterrupted run's.

usage: kill_triaxial_test.py QUICKSAND SCENE WORKDIR [--seeds 1,2,3] [--kills 8]

The scene (tests/data/kill_triaxial.toml) compresses a 120-grain sample into DIR/compression/
and shears it undrained into DIR/, with a checkpoint every 5000 steps. A kill lands once the run
has passed a random step of the whole run (the compression's steps then the shear's; a quarter of
the kills within 3000 steps after the compression's end, where the run switches stage: the
compression's last files, the pore mesh, the shear's first rows), then 0-50 ms more. The run is
then continued as docs/commands.md tells a user: `--restart DIR/checkpoint.h5` once the shear has
one, else `--restart DIR/compression/checkpoint.h5` once the compression has one, else started
again. Both stages' series.csv, series.h5, grains.csv, checkpoint.h5, run.pvd, snapshots and
run.json outcomes must equal the reference's byte for byte, and DIR/run.json must name the same
compressed sample. Exit 0 when all hold, 1 with every difference listed.
"""
import argparse
import json
import os
import random
import shutil
import signal
import sys
import time

from kill_restart_test import finish, last_step
from run_dir_compare import report, triaxial_differences
import subprocess


def run(quicksand, scene, out):
    """The run continued from its newest checkpoint, or started (again) when it has none."""
    cmd = [quicksand, "run", scene, "-o", out]
    for checkpoint in (os.path.join(out, "checkpoint.h5"), os.path.join(out, "compression", "checkpoint.h5")):
        if os.path.exists(checkpoint):
            cmd += ["--restart", checkpoint]
            break
    return subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)


def progress(out):
    """The step of the run's last complete series row, the shear's once it has one."""
    shear = last_step(out)
    return shear if shear >= 0 else last_step(os.path.join(out, "compression"))


def kill_targets(rng, kills, switch, end):
    """Increasing steps: a quarter just after the stage switch, the rest anywhere."""
    near = kills // 4
    return sorted([rng.uniform(switch, switch + 3000) for _ in range(near)] +
                  [rng.uniform(0.03, 0.98) * end for _ in range(kills - near)])


def killed_run(quicksand, scene, out, targets, rng):
    """Kills the run once past each target step, continuing it each time, then lets it finish.
    Returns the kills made."""
    made = 0
    for target in targets:
        proc = run(quicksand, scene, out)
        while proc.poll() is None and progress(out) < target:
            time.sleep(0.002)
        time.sleep(rng.uniform(0.0, 0.05))
        if proc.poll() is not None:
            finish(proc, f"{out}: run {made + 1}")
            return made
        proc.send_signal(signal.SIGKILL)
        proc.wait()
        made += 1
    finish(run(quicksand, scene, out), f"{out}: the last continuation")
    return made


def sample_of(out):
    with open(os.path.join(out, "run.json")) as f:
        return os.path.relpath(json.load(f)["triaxial"]["compressed_sample"], os.path.abspath(out))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("quicksand")
    ap.add_argument("scene")
    ap.add_argument("workdir")
    ap.add_argument("--seeds", default="1,2,3")
    ap.add_argument("--kills", type=int, default=8)
    args = ap.parse_args()
    shutil.rmtree(args.workdir, ignore_errors=True)
    os.makedirs(args.workdir)
    reference = os.path.join(args.workdir, "reference")
    finish(run(args.quicksand, args.scene, reference), "the uninterrupted run")
    switch, end = last_step(os.path.join(reference, "compression")), last_step(reference)
    print(f"reference: compressed at step {switch}, sheared to step {end}")
    problems = []
    for seed in [int(s) for s in args.seeds.split(",")]:
        out = os.path.join(args.workdir, f"killed_{seed}")
        rng = random.Random(seed)
        targets = kill_targets(rng, args.kills, switch, end)
        made = killed_run(args.quicksand, args.scene, out, targets, rng)
        found = triaxial_differences(reference, out)
        if os.path.exists(os.path.join(out, "run.json")) and sample_of(out) != sample_of(reference):
            found.append(f"{out}/run.json: sheared {sample_of(out)}, expected {sample_of(reference)}")
        near = sum(switch <= t <= switch + 3000 for t in targets[:made])
        if made < args.kills:
            found.append(f"{out}: only {made} of {args.kills} kills landed before the run finished")
        print(f"seed {seed}: {made} kills ({near} at the stage switch): "
              f"{'same files as the uninterrupted run' if not found else 'DIFFERENT'}")
        problems += found
    return report(problems)


if __name__ == "__main__":
    sys.exit(main())
