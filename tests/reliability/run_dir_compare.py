"""What the reliability tests share: comparing a run directory with a reference run's, and the
PASS / FAIL report CTest reads."""
import filecmp
import json
import os

COMPARED = ["series.csv", "series.h5", "grains.csv", "checkpoint.h5", "run.pvd"]


def differences(reference, candidate):
    """Every way the candidate run directory differs from the reference: the engine's files and
    every snapshot byte for byte, run.json's outcome (a file the reference lacks is not compared)."""
    found = []
    for name in COMPARED:
        a, b = os.path.join(reference, name), os.path.join(candidate, name)
        if not os.path.exists(a):
            continue
        if not os.path.exists(b):
            found.append(f"{b}: missing")
        elif not filecmp.cmp(a, b, shallow=False):
            found.append(f"{b}: differs from {a}")
    snap_a, snap_b = os.path.join(reference, "snapshots"), os.path.join(candidate, "snapshots")
    files_a = sorted(os.path.relpath(os.path.join(d, f), snap_a) for d, _, fs in os.walk(snap_a) for f in fs)
    files_b = sorted(os.path.relpath(os.path.join(d, f), snap_b) for d, _, fs in os.walk(snap_b) for f in fs)
    if files_a != files_b:
        found.append(f"{snap_b}: holds {sorted(set(files_b) ^ set(files_a))} where the reference differs")
    for f in set(files_a) & set(files_b):
        if not filecmp.cmp(os.path.join(snap_a, f), os.path.join(snap_b, f), shallow=False):
            found.append(f"{os.path.join(snap_b, f)}: differs")
    outcome = lambda d: json.load(open(os.path.join(d, "run.json")))["outcome"]
    if os.path.exists(os.path.join(candidate, "run.json")):
        a, b = outcome(reference), outcome(candidate)
        for key in ("status", "message", "steps", "final_step", "time"):
            if a[key] != b[key]:
                found.append(f"{candidate}/run.json: outcome.{key} {b[key]!r}, expected {a[key]!r}")
    else:
        found.append(f"{candidate}/run.json: missing")
    return found


def triaxial_differences(reference, candidate):
    """differences() of a triaxial run directory's two stages: compression/, then the shear's."""
    return differences(os.path.join(reference, "compression"), os.path.join(candidate, "compression")) + \
        differences(reference, candidate)


def report(problems):
    """Prints the problems (FAIL) or PASS; the exit code."""
    if problems:
        print("FAIL:\n  " + "\n  ".join(problems))
        return 1
    print("PASS")
    return 0
