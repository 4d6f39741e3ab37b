#!/usr/bin/env python3
"""A run whose memory runs out: it stops with exit 1 and a message naming the checkpoint, every
file of the step it stopped at written (none half-written), and --restart with memory again ends
with the uninterrupted run's files.

usage: out_of_memory_test.py QUICKSAND DATA_DIR WORKDIR

Memory runs out under an address-space limit (RLIMIT_AS, `ulimit -v`: allocations then fail;
under a cgroup's limit the process is killed instead, reliability.kill_restart's case). HDF5 and
VTK crash when an allocation fails inside them, so the run keeps room in its address space for its
outputs (run.json's output.room_bytes) and gives it to them while they run. The limit is cut, once
the run of tests/data/kill_restart.toml (pore water, snapshots) has written its first checkpoint
and holds its room (the process stopped meanwhile), to 4 MiB below what the process maps: the
next outputs have the room less 4 MiB, and the room cannot be taken back after them. Expected: exit
1, "out of memory: the N MB ... were not free again after its outputs (...); the run stopped at step
S; resume with --restart DIR/checkpoint.h5", run.json's status "error" at final step S, no
*.partial file, `quicksand measure` reads the checkpoint as step S, and the continuation's files
equal the uninterrupted run's byte for byte. Without the room the run dies of SIGSEGV in HDF5's
H5Fcreate or SIGABRT in VTK. Exit 0 when all hold.
"""
import json
import os
import re
import resource
import shutil
import signal
import subprocess
import sys
import time

from run_dir_compare import differences, report

LESS = 4 << 20  # bytes below the process's mapped size


def mapped(pid):
    with open(f"/proc/{pid}/status") as f:
        return next(int(line.split()[1]) * 1024 for line in f if line.startswith("VmSize:"))


def holds_room(pid, room):
    """Whether the process maps its room now: an inaccessible mapping of exactly that size."""
    page = os.sysconf("SC_PAGE_SIZE")
    size = (room + page - 1) // page * page
    with open(f"/proc/{pid}/maps") as f:
        for line in f:
            fields = line.split()
            begin, end = (int(x, 16) for x in fields[0].split("-"))
            if end - begin == size and fields[1] == "---p":
                return True
    return False


def cut_when_holding(job, out, room):
    """Once out/checkpoint.h5 exists, stops the job until it holds its room (not amid its outputs),
    then limits its address space to LESS below its size then. False when it ended first."""
    deadline = time.time() + 300
    while not os.path.exists(os.path.join(out, "checkpoint.h5")):
        if job.poll() is not None or time.time() > deadline:
            return False
        time.sleep(0.002)
    while job.poll() is None and time.time() < deadline:
        os.kill(job.pid, signal.SIGSTOP)
        try:
            if holds_room(job.pid, room):
                limit = mapped(job.pid) - LESS
                resource.prlimit(job.pid, resource.RLIMIT_AS, (limit, limit))
                return True
        finally:
            os.kill(job.pid, signal.SIGCONT)
        time.sleep(0.001)
    return False


def main():
    exe, data, work = sys.argv[1:4]
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    scene = os.path.join(data, "kill_restart.toml")
    reference, out = os.path.join(work, "reference"), os.path.join(work, "limited")
    r = subprocess.run([exe, "-j", "1", "run", scene, "-o", reference], capture_output=True, text=True, timeout=600)
    if r.returncode != 0:
        return report([f"{scene}: the uninterrupted run: exit {r.returncode}\n{r.stderr}"])
    room = json.load(open(os.path.join(reference, "run.json")))["output"]["room_bytes"]
    if room <= LESS:
        return report([f"{reference}/run.json: output.room_bytes {room}, expected more than {LESS}"])

    job = subprocess.Popen([exe, "-j", "1", "run", scene, "-o", out], stdout=subprocess.PIPE,
                           stderr=subprocess.STDOUT, text=True)
    cut = cut_when_holding(job, out, room)
    try:
        log = job.communicate(timeout=300)[0]
    except subprocess.TimeoutExpired:
        job.kill()
        return report([f"{out}: still running 300 s after its memory was cut\n{job.communicate()[0]}"])
    if not cut:
        return report([f"{out}: ended (exit {job.returncode}) before its memory could be cut while it held "
                       f"its room of {room} bytes\n{log}"])
    checkpoint = os.path.join(out, "checkpoint.h5")
    said = re.search(r"quicksand: out of memory: the \d+ MB of address space the run keeps for writing its files "
                     r"were not free again after its outputs \(.*?\); the run stopped at step (\d+); resume with "
                     r"--restart (\S+)\s", log)
    if job.returncode != 1 or not said or said.group(2) != checkpoint:
        return report([f"{out}: exit {job.returncode}, expected 1 and \"out of memory: ... the run stopped at step "
                       f"S; resume with --restart {checkpoint}\"\n{log}"])
    step = int(said.group(1))
    problems = []
    outcome = json.load(open(os.path.join(out, "run.json")))["outcome"]
    if outcome["status"] != "error" or outcome["final_step"] != step:
        problems.append(f"{out}/run.json: outcome {outcome}, expected status error at final step {step}")
    partial = [os.path.join(d, f) for d, _, fs in os.walk(out) for f in fs if f.endswith(".partial")]
    if partial:
        problems.append(f"{out}: half-written files left: {partial}")
    measured = subprocess.run([exe, "measure", checkpoint], capture_output=True, text=True, timeout=600)
    if measured.returncode != 0 or f"step {step}," not in measured.stdout:
        return report(problems + [f"{checkpoint} does not read as step {step}: exit {measured.returncode}\n"
                                  f"{measured.stdout}{measured.stderr}"])
    r = subprocess.run([exe, "-j", "1", "run", scene, "-o", out, "--restart", checkpoint], capture_output=True,
                       text=True, timeout=600)
    if r.returncode != 0:
        return report(problems + [f"{out}: the continuation: exit {r.returncode}\n{r.stderr}"])
    problems += differences(reference, out)
    print(f"memory cut after the first checkpoint: stopped at step {step} (exit 1), continued from it: "
          f"{'same files' if not problems else 'PROBLEMS'}")
    return report(problems)


if __name__ == "__main__":
    sys.exit(main())
