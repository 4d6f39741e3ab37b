#!/usr/bin/env python3
"""One writer per run directory (docs/reliability.md): while a run writes DIR, a second
`quicksand run ... -o DIR` (plain, with --overwrite, or started at the same moment as the first)
exits 2 naming DIR and the holder's
pid, and touches none of its files: the first run's two stages equal an undisturbed run's byte for
byte. A run that ended, or was killed (SIGKILL), leaves no lock behind: the directory takes the
next run at once.

usage: one_writer_test.py QUICKSAND SCENE WORKDIR

The scene is tests/data/kill_triaxial.toml (a 120-grain triaxial run of a few seconds). Exit 0
when all hold, 1 with every failure listed.
"""
import os
import shutil
import signal
import subprocess
import sys
import time

from run_dir_compare import report, triaxial_differences


def start(quicksand, scene, out, *flags):
    return subprocess.Popen([quicksand, "-j", "1", "run", scene, "-o", out, *flags],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def finish(proc):
    out, err = proc.communicate(timeout=600)
    return proc.returncode, out + err


def locked_by(proc, out, problems):
    """Waits until proc holds out's lock (its pid in run.lock); False if it never does."""
    lock = os.path.join(out, "run.lock")
    deadline = time.time() + 60
    while time.time() < deadline and proc.poll() is None:
        if os.path.exists(lock) and open(lock).read().strip() == str(proc.pid):
            return True
        time.sleep(0.01)
    problems.append(f"{out}: the run (pid {proc.pid}) never held run.lock (rc {proc.poll()})")
    return False


def refused_while_running(quicksand, scene, work, reference, problems):
    busy = os.path.join(work, "busy")
    first = start(quicksand, scene, busy)
    if not locked_by(first, busy, problems):
        finish(first)
        return
    # Held stopped while the others try: a run of a few seconds could end before they start on a
    # loaded machine (seen in CI beside a build), and a stopped process keeps its lock.
    first.send_signal(signal.SIGSTOP)
    for flags in ([], ["--overwrite"]):
        rc, text = finish(start(quicksand, scene, busy, *flags))
        expected = f"{busy} is being written by another quicksand process (pid {first.pid})"
        if rc != 2 or expected not in text:
            problems.append(f"a second run {flags} into {busy}: rc {rc}, expected 2 with '{expected}':\n{text}")
    if first.poll() is not None:
        problems.append("the first run ended before the second ones were refused: the test proved nothing")
    first.send_signal(signal.SIGCONT)
    rc, text = finish(first)
    if rc != 0:
        problems.append(f"the first run: rc {rc}\n{text}")
    problems.extend(triaxial_differences(reference, busy))
    rc, text = finish(start(quicksand, scene, busy, "--overwrite"))
    if rc != 0:
        problems.append(f"a run into {busy} after the first ended: rc {rc}\n{text}")


def free_after_a_kill(quicksand, scene, work, problems):
    killed = os.path.join(work, "killed")
    proc = start(quicksand, scene, killed)
    if locked_by(proc, killed, problems):
        proc.send_signal(signal.SIGKILL)
    finish(proc)
    rc, text = finish(start(quicksand, scene, killed, "--overwrite"))
    if rc != 0:
        problems.append(f"a run into {killed} after SIGKILL of the one before: rc {rc}\n{text}")


def one_of_two_at_once(quicksand, scene, work, reference, problems):
    twin = os.path.join(work, "twin")
    results = [finish(p) for p in [start(quicksand, scene, twin), start(quicksand, scene, twin)]]
    codes = sorted(rc for rc, _ in results)
    if codes != [0, 2]:
        problems.append(f"two runs started at once into {twin}: rc {codes}, expected one 0 and one 2:\n" +
                        "\n".join(text for _, text in results))
        return
    loser = next(text for rc, text in results if rc == 2)
    if f"{twin} is being written by another quicksand process" not in loser:
        problems.append(f"the refused twin does not say why:\n{loser}")
    problems.extend(triaxial_differences(reference, twin))


def main(argv):
    if len(argv) != 4:
        sys.exit(__doc__)
    quicksand, scene, work = argv[1:]
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    problems = []
    reference = os.path.join(work, "reference")
    rc, text = finish(start(quicksand, scene, reference))
    if rc != 0:
        return report([f"the reference run: rc {rc}\n{text}"])
    refused_while_running(quicksand, scene, work, reference, problems)
    free_after_a_kill(quicksand, scene, work, problems)
    one_of_two_at_once(quicksand, scene, work, reference, problems)
    print("one_writer_test: a second writer while a run goes, after a SIGKILL, and two at once")
    return report(problems)


if __name__ == "__main__":
    sys.exit(main(sys.argv))
