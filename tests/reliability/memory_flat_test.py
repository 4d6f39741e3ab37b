#!/usr/bin/env python3
"""A long wet run's resident memory stays flat: nothing a step, a row, a snapshot or a checkpoint
allocates is left behind.

usage: memory_flat_test.py QUICKSAND SCENE WORKDIR [--limit-mb 4]

Runs the scene (tests/data/memory_flat.toml: 2000 wet grains, 60000 steps, a row every 100, a
snapshot and a checkpoint every 4000) and samples the process's VmRSS (/proc/PID/status) every
0.1 s with the run's progress (series.csv's last step). The median RSS over the last quarter of
the steps may exceed the median over the second quarter (the first holds the start-up: the mesh,
the first snapshot's buffers) by at most the limit, 4 MB. Measured 0.3-0.6 MB of noise on 77 MB,
and once 2.35 MB on 94 MB (a CI run, 2026-12-21: the allocator's heap, not a trend); a leak of
200 bytes a step (6 MB between the quarters) fails it. Exit 0 and PASS, or 1 and FAIL.
"""
import argparse
import os
import statistics
import subprocess
import sys
import time

from kill_restart_test import last_step


def resident_kb(pid):
    with open(f"/proc/{pid}/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    return None


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("quicksand")
    ap.add_argument("scene")
    ap.add_argument("workdir")
    ap.add_argument("--limit-mb", type=float, default=4.0)
    args = ap.parse_args()
    proc = subprocess.Popen([args.quicksand, "run", args.scene, "-o", args.workdir, "--overwrite"],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    samples = []  # (step, kB)
    while proc.poll() is None:
        try:
            kb = resident_kb(proc.pid)
        except OSError:  # it has just exited
            break
        step = last_step(args.workdir)
        if kb is not None and step >= 0:
            samples.append((step, kb))
        time.sleep(0.1)
    out, _ = proc.communicate()
    if proc.returncode != 0:
        print(f"FAIL: the run exited {proc.returncode}:\n{out}")
        return 1
    steps = last_step(args.workdir)
    second = [kb for s, kb in samples if steps / 4 <= s < steps / 2]
    last = [kb for s, kb in samples if s >= 3 * steps / 4]
    if len(second) < 5 or len(last) < 5:
        print(f"FAIL: too few samples ({len(second)} in the second quarter, {len(last)} in the last)")
        return 1
    a, b = statistics.median(second) / 1024, statistics.median(last) / 1024
    print(f"resident memory over {steps} steps ({len(samples)} samples): median {a:.1f} MB in the "
          f"second quarter, {b:.1f} MB in the last, peak {max(kb for _, kb in samples) / 1024:.1f} MB")
    if b - a > args.limit_mb:
        print(f"FAIL: it grew by {b - a:.2f} MB, more than {args.limit_mb} MB")
        return 1
    print("PASS")
    return 0


if __name__ == "__main__":
    sys.exit(main())
