#!/usr/bin/env python3
"""A disk that fills up while a run writes: the run stops with exit 5 naming the file, the last
checkpoint stays valid, and --restart (with room again) ends with the uninterrupted run's files.

usage: full_disk_test.py QUICKSAND DATA_DIR WORKDIR [--no-snapshots]

--no-snapshots: a build without VTK writes no snapshots, so the contacts.vtp case is not one of
its cases (the three series.csv cases still run).

The full disk is a file-size limit (RLIMIT_FSIZE, with SIGXFSZ ignored: a write past it fails
with EFBIG as one past a full disk fails with ENOSPC), so no mount or root is needed. The cases
(scene, limit) make different files the first that cannot grow: series.csv before any checkpoint,
series.csv after some (tests/data/full_disk.toml writes a row every step), series.h5 at a
checkpoint (an HDF5 file whose flush fails: the library once crashed at exit on it), and a snapshot piece,
contacts.vtp of step 0, with room left for the checkpoint (tests/data/kill_restart.toml, whose
contacts.vtp is its largest file: 953 kB against the checkpoint's 917 kB). For each: exit code 5
and a message naming what failed and the checkpoint to resume from (or that none could be
written); no *.partial file left; `quicksand measure` reads that checkpoint as its step; the run
continued from it (or run again) without the limit ends with series.csv, series.h5, grains.csv,
checkpoint.h5, run.pvd and every snapshot equal byte for byte to the uninterrupted run's. Exit 0 when all hold.
"""
import os
import re
import resource
import shutil
import signal
import subprocess
import sys

from run_dir_compare import differences, report

# (scene, file-size limit in kB, the file expected to fail first)
CASES = [("full_disk.toml", 20, "series.csv"), ("full_disk.toml", 120, "series.csv"),
         ("full_disk.toml", 300, "series.h5"), ("kill_restart.toml", 930, "contacts.vtp")]


def limited(kb):
    def apply():
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (kb * 1024, kb * 1024))
    return apply


def quicksand(args, limit_kb=None):
    return subprocess.run(args, capture_output=True, text=True, timeout=600,
                          preexec_fn=limited(limit_kb) if limit_kb else None)


def check_case(exe, data, work, scene_name, kb, expected_file, references):
    """The problems of one case (an empty list when it holds)."""
    scene = os.path.join(data, scene_name)
    reference = references.setdefault(scene_name, os.path.join(work, "reference_" + scene_name))
    if not os.path.exists(os.path.join(reference, "run.json")):
        r = quicksand([exe, "run", scene, "-o", reference])
        if r.returncode != 0:
            return [f"{scene}: the uninterrupted run: exit {r.returncode}\n{r.stderr}"]
    out = os.path.join(work, f"{scene_name}_{kb}kB")
    where = f"{out} (files limited to {kb} kB)"
    r = quicksand([exe, "run", scene, "-o", out], kb)
    text = r.stdout + r.stderr
    if r.returncode != 5:
        return [f"{where}: exit code {r.returncode}, expected 5:\n{text}"]
    m = re.search(r"quicksand: (.* could not be written \((\S+?): .*?\)); the run stopped at step (\d+): "
                  r"(resume with --restart (\S+) \(its state of step (\d+)\)|no checkpoint could be written)", text)
    if not m:
        return [f"{where}: expected 'X could not be written (FILE: ...); the run stopped at step N: "
                f"resume with --restart ...', got:\n{text}"]
    problems = []
    failed = os.path.basename(m.group(2)).replace(".partial", "")
    if failed != expected_file:
        problems.append(f"{where}: {failed} failed first, expected {expected_file}")
    partial = [os.path.join(d, f) for d, _, fs in os.walk(out) for f in fs if f.endswith(".partial")]
    if partial:
        problems.append(f"{where}: half-written files left: {partial}")
    checkpoint = os.path.join(out, "checkpoint.h5")
    if m.group(5):
        measured = quicksand([exe, "measure", checkpoint])
        if measured.returncode != 0 or f"step {m.group(6)}," not in measured.stdout:
            return problems + [f"{where}: the checkpoint to resume from does not read as step "
                               f"{m.group(6)}: exit {measured.returncode}\n{measured.stdout}{measured.stderr}"]
        r = quicksand([exe, "run", scene, "-o", out, "--restart", checkpoint])
    else:
        r = quicksand([exe, "run", scene, "-o", out, "--overwrite"])
    if r.returncode != 0:
        return problems + [f"{where}: the continuation: exit {r.returncode}\n{r.stderr}"]
    problems += differences(reference, out)
    print(f"{scene_name}, {kb} kB: {failed} failed at step {m.group(3)}; "
          f"{'continued from step ' + m.group(6) if m.group(5) else 'no checkpoint, run again'}: "
          f"{'same files' if not problems else 'PROBLEMS'}")
    return problems


def main():
    exe, data, work = sys.argv[1:4]
    snapshots = "--no-snapshots" not in sys.argv[4:]
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    problems, references = [], {}
    for scene_name, kb, expected_file in CASES:
        if expected_file.endswith(".vtp") and not snapshots:
            continue
        problems += check_case(exe, data, work, scene_name, kb, expected_file, references)
    return report(problems)


if __name__ == "__main__":
    sys.exit(main())
