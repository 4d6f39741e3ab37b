#!/usr/bin/env python3
"""`quicksand measure` on the checkpoints of a finished triaxial run (cli.triaxial's: 300 grains
compressed to rest at 5 kPa, then sheared undrained to eps_z = 0.2%), checked against what the
command does not compute itself.

usage: measure_test.py QUICKSAND TRIAXIAL_RUN_DIR WORKDIR

Independent checks (a different computation of the same quantity):
- the dry sample at rest: the walls' p within 1% of the scene's 5 kPa (the equilibrium test's
  stress tolerance); the contacts' Christoffersen p' within 2% of the walls' p (the walls' forces
  over their areas), and every component of the Christoffersen tensor (every contact, wall
  contacts included, f (x) b over the box volume) within 1% of p of the tensor from the walls'
  contact forces and where they act (the average-stress theorem: two different sums);
- the sheared undrained sample: p' + u_b within 1% of p (Terzaghi's effective stress: the
  contacts, the pore water and the walls are three separate sums);
- E_kin from grains.csv (the same state written as text), with masses from the radii and the
  density in run.json, to 1e-5 relative.
Guards (they restate the code: the same numbers through another path): the step is run.json's
final step; u_b and Cn are series.csv's last row; p' is the trace of the printed tensor over 3.
Bad input: a missing file, a truncated checkpoint and a scene file each exit 2 naming the file;
a state without contacts prints no nan or inf. Exit 0 when all hold.
"""
import csv
import json
import math
import os
import re
import shutil
import subprocess
import sys

NUMBER = r"(-?[0-9.]+(?:e[-+]?[0-9]+)?|-?nan|-?inf)"
failures = []


def check(ok, what):
    if not ok:
        failures.append(what)


def close(a, b, tol, what):
    check(abs(a - b) <= tol, f"{what}: {a} against {b} (tolerance {tol})")


def measure(exe, checkpoint, expect_exit=0):
    r = subprocess.run([exe, "measure", checkpoint], capture_output=True, text=True, timeout=120)
    out = r.stdout + r.stderr
    check(r.returncode == expect_exit, f"measure {checkpoint}: exit {r.returncode}, expected {expect_exit}\n{out}")
    return out


def scalar(out, name):
    m = re.search(re.escape(name) + r" = " + NUMBER, out)
    if not m:
        failures.append(f"no '{name} = ...' in:\n{out}")
        return math.nan
    return float(m.group(1))


def tensor_after(out, heading):
    """The 3x3 matrix printed on the three lines after the line that starts with heading."""
    lines = out.splitlines()
    for i, line in enumerate(lines):
        if line.strip().startswith(heading):
            return [[float(v) for v in lines[i + 1 + r].split()] for r in range(3)]
    failures.append(f"no '{heading}' tensor in:\n{out}")
    return [[math.nan] * 3 for _ in range(3)]


def last_row(run_dir):
    with open(os.path.join(run_dir, "series.csv")) as f:
        return list(csv.DictReader(f))[-1]


def kinetic_energy_of(grains_csv, density):
    energy = 0.0
    with open(grains_csv) as f:
        for g in csv.DictReader(f):
            r = float(g["radius"])
            m = density * 4.0 / 3.0 * math.pi * r ** 3
            v2 = sum(float(g[k]) ** 2 for k in ("vx", "vy", "vz"))
            w2 = sum(float(g[k]) ** 2 for k in ("wx", "wy", "wz"))
            energy += 0.5 * m * v2 + 0.5 * (0.4 * m * r * r) * w2
    return energy


def check_common(out, run_dir, record):
    step = int(re.search(r": step ([0-9]+),", out).group(1))
    check(step == record["outcome"]["final_step"],
          f"{run_dir}: measure says step {step}, run.json's final step is {record['outcome']['final_step']}")
    effective = tensor_after(out, "effective stress")
    p_eff = scalar(out, "p'")
    close(sum(effective[i][i] for i in range(3)) / 3.0, p_eff, 1e-5 * abs(p_eff) + 1e-9,
          f"{run_dir}: trace / 3 of the printed tensor against p'")
    row = last_row(run_dir)
    check(int(row["step"]) == step, f"{run_dir}: series.csv's last row is step {row['step']}, not {step}")
    close(scalar(out, "u_b"), float(row["u_b"]), 1e-5 * abs(float(row["u_b"])) + 1e-9, f"{run_dir}: u_b")
    close(scalar(out, "Cn"), float(row["cn"]), 1e-5, f"{run_dir}: Cn")
    e_kin = kinetic_energy_of(os.path.join(run_dir, "grains.csv"), record["grains"]["density"])
    close(scalar(out, "E_kin"), e_kin, 1e-5 * e_kin, f"{run_dir}: E_kin against grains.csv")
    return effective


def check_dry_at_rest(exe, run_dir):
    record = json.load(open(os.path.join(run_dir, "run.json")))
    check(record["outcome"]["status"] == "equilibrium", f"{run_dir}: the compression is not at rest: {record['outcome']}")
    out = measure(exe, os.path.join(run_dir, "checkpoint.h5"))
    effective = check_common(out, run_dir, record)
    p, p_eff = scalar(out, "p"), scalar(out, "p'")
    close(p, 5000.0, 0.01 * 5000.0, f"{run_dir}: the walls' p at rest against the servo's 5 kPa")
    close(p_eff, p, 0.02 * p, f"{run_dir}: Christoffersen p' against the walls' p")
    boundary = tensor_after(out, "stress from the walls' contact forces")
    for r in range(3):
        for c in range(3):
            close(effective[r][c], boundary[r][c], 0.01 * p,
                  f"{run_dir}: component {r}{c} of the Christoffersen tensor against the boundary's")
    check("undefined" not in out, f"{run_dir}: a sample at rest has every measure defined:\n{out}")


def check_sheared_undrained(exe, run_dir):
    record = json.load(open(os.path.join(run_dir, "run.json")))
    check(record["outcome"]["status"] == "axial_strain", f"{run_dir}: the shear did not end at its strain")
    out = measure(exe, os.path.join(run_dir, "checkpoint.h5"))
    check_common(out, run_dir, record)
    p, p_eff, u_b = scalar(out, "p"), scalar(out, "p'"), scalar(out, "u_b")
    check(u_b > 0.5 * p, f"{run_dir}: the undrained loose sample's u_b {u_b} should carry most of p {p}")
    close(p_eff + u_b, p, 0.01 * p, f"{run_dir}: p' + u_b against the walls' p")


def check_bad_input(exe, run_dir, work):
    missing = os.path.join(work, "no_such_checkpoint.h5")
    out = measure(exe, missing, 2)
    check(missing in out and "no such checkpoint file" in out, f"a missing checkpoint is not named:\n{out}")
    truncated = os.path.join(work, "truncated.h5")
    with open(os.path.join(run_dir, "checkpoint.h5"), "rb") as f, open(truncated, "wb") as g:
        g.write(f.read(3000))
    out = measure(exe, truncated, 2)
    check(truncated in out and "corrupt" in out, f"a truncated checkpoint is not named:\n{out}")
    scene = os.path.join(work, "scene.toml")
    with open(scene, "w") as f:
        f.write("seed = 1\n")
    out = measure(exe, scene, 2)
    check(scene in out and "not an HDF5 file" in out, f"a scene file given as a checkpoint is not named:\n{out}")


def check_no_contacts(exe, work):
    """Ten steps of a dilute cloud: no contact, no stress; every ratio says why it has no value."""
    scene = os.path.join(work, "cloud.toml")
    with open(scene, "w") as f:
        f.write("seed = 3\n[grains]\ncount = 60\nradius = [0.45e-3, 0.9e-3]\nsolid_fraction = 0.05\n"
                "[walls]\nall = { control = \"servo\", stress = 5.0e3 }\n[run]\nsteps = 10\n")
    run = subprocess.run([exe, "run", scene, "-o", os.path.join(work, "cloud"), "--overwrite"],
                         capture_output=True, text=True, timeout=120)
    check(run.returncode == 0, f"the cloud's run: exit {run.returncode}\n{run.stderr}")
    out = measure(exe, os.path.join(work, "cloud", "checkpoint.h5"))
    check(not re.search(r"\bnan\b|\binf\b", out), f"a state without contacts prints nan or inf:\n{out}")
    check("homogeneity: undefined (the sample carries no effective stress)" in out, f"no reason given:\n{out}")
    check("unbalanced force ratio undefined (no contact force)" in out, f"no reason for the force ratio:\n{out}")


def main():
    exe, triaxial, work = sys.argv[1:4]
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    check_dry_at_rest(exe, os.path.join(triaxial, "compression"))
    check_sheared_undrained(exe, triaxial)
    check_bad_input(exe, triaxial, work)
    check_no_contacts(exe, work)
    for f in failures:
        print("FAIL:", f)
    print("FAIL" if failures else "measure_test: passed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
