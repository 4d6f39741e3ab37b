"""`quicksand plot` on hand-written run directories: the stress plots get a second panel when the
runs' stress scales differ by more than 10x (a liquefying and a hardening sample), not otherwise;
summary.csv has a row per run with the sample's homogeneity and its share of contacts at their
caps from its run.json; cyclic runs add
their two charts and their load and N_L to the summary (a run that did not liquefy says so), and a
cyclic run's series without the cycle column is refused by name.

usage: plot_test.py QUICKSAND_BINARY
"""
import csv
import json
import math
import os
import subprocess
import sys
import tempfile

COLUMNS = ("step", "eps_z", "eps_v", "eps_v_cells", "p", "q", "p_eff", "q_eff", "u_b", "cn", "cn_mech")


def write_run(path, peak_kpa, homogeneity=None, mobilised=None):
    """A run directory with a series.csv whose p' and q rise linearly to peak_kpa."""
    os.makedirs(path)
    with open(os.path.join(path, "series.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(COLUMNS)
        for k in range(11):
            s = 1e3 * (5.0 + (peak_kpa - 5.0) * k / 10)
            w.writerow([k, 1e-3 * k, 0, 0, s, 0.5 * s, s, 0.5 * s, 0, 3.0, 4.0])
    if homogeneity is not None:
        with open(os.path.join(path, "run.json"), "w") as f:
            json.dump({"final": {"homogeneity": homogeneity, "mobilised_contacts": mobilised}}, f)


CYCLIC_COLUMNS = COLUMNS + ("cycle", "sigma_x_min", "sigma_x_max", "sigma_y_min", "sigma_y_max", "sigma_z_min", "sigma_z_max")


def write_cyclic_run(path, csr, n_l, cycles=40.0, with_cycle=True):
    """A cyclic shear's run directory: p' falls linearly over its cycles, q = 2 CSR 5 kPa sin."""
    os.makedirs(path)
    columns = CYCLIC_COLUMNS if with_cycle else tuple(c for c in CYCLIC_COLUMNS if c != "cycle")
    end = n_l if n_l is not None else cycles
    with open(os.path.join(path, "series.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(columns)
        for k in range(41):
            n = end * k / 40
            q = 2 * csr * 5e3 * math.sin(2 * math.pi * n)
            p_eff = 5e3 * (1 - 0.96 * k / 40)
            row = dict(zip(COLUMNS, [k, 0, 0, 0, 5e3 + q / 3, abs(q), p_eff, abs(q), 5e3 - p_eff, 3.0, 4.0]))
            row.update({"cycle": n, "sigma_x_min": 5e3, "sigma_x_max": 5e3, "sigma_y_min": 5e3, "sigma_y_max": 5e3,
                        "sigma_z_min": 5e3 + q, "sigma_z_max": 5e3 + q})
            w.writerow([row[c] for c in columns])
    with open(os.path.join(path, "run.json"), "w") as f:
        json.dump({"triaxial": {"mode": "cyclic", "cyclic": {"control": "stress", "csr": csr, "strain_amplitude": 0.0}},
                   "cyclic": {"cycles": end, "cycles_to_liquefaction": n_l, "criterion": "p_eff" if n_l else ""}}, f)


def plot(binary, out, runs, expect_failure=False):
    r = subprocess.run([binary, "plot", *runs, "-o", out], capture_output=True, text=True)
    if expect_failure:
        return r
    if r.returncode != 0:
        sys.exit(f"plot_test: quicksand plot exited {r.returncode}:\n{r.stdout}{r.stderr}")
    return r.stdout


def main(binary):
    with tempfile.TemporaryDirectory() as work:
        small, large, near = (os.path.join(work, n) for n in ("small", "large", "near"))
        write_run(small, 6.0, {"centre_ratio": 0.97, "window_spread": 0.21},
                  {"contacts": 400, "sliding": 250, "rolling": 100, "either": 300})
        write_run(large, 100.0)
        write_run(near, 40.0)
        two = plot(binary, os.path.join(work, "two"), [small, large])
        for name in ("q_p.png", "stress_strain.png"):
            if f"{name} (two panels" not in two:
                sys.exit(f"plot_test: {name} of runs at 6 and 100 kPa has no second panel:\n{two}")
        if "coordination.png (two panels" in two:
            sys.exit("plot_test: the coordination plot is not a stress plot, yet has two panels")
        one = plot(binary, os.path.join(work, "one"), [small, near])
        if "two panels" in one:
            sys.exit(f"plot_test: runs at 6 and 40 kPa (under 10x apart) got two panels:\n{one}")
        with open(os.path.join(work, "two", "summary.csv"), newline="") as f:
            rows = {os.path.basename(r["run"]): r for r in csv.DictReader(f)}
        if rows["small"]["centre_ratio"] != "0.97" or rows["large"]["centre_ratio"] != "none":
            sys.exit(f"plot_test: summary.csv's centre_ratio: {rows}")
        if rows["small"]["mobilised"] != "0.75" or rows["large"]["mobilised"] != "none":
            sys.exit(f"plot_test: summary.csv's share of mobilised contacts: {rows}")
        if rows["small"]["n_l"] != "none" or os.path.exists(os.path.join(work, "two", "liquefaction_curve.png")):
            sys.exit(f"plot_test: monotonic runs got a cyclic load or chart: {rows['small']}")
        cyclic_checks(binary, work, small)
    print("plot_test: passed")


def cyclic_checks(binary, work, monotonic):
    strong, weak, runout = (os.path.join(work, n) for n in ("strong", "weak", "runout"))
    write_cyclic_run(strong, 0.3, 4.5)
    write_cyclic_run(weak, 0.4, 2.5)
    write_cyclic_run(runout, 0.1, None)
    out = plot(binary, os.path.join(work, "cyclic"), [f"{strong}=medium", f"{weak}=medium", f"{runout}=medium", monotonic])
    for name in ("cyclic_paths.png", "liquefaction_curve.png"):
        if not os.path.getsize(os.path.join(work, "cyclic", name)) or name not in out:
            sys.exit(f"plot_test: no {name} for cyclic runs:\n{out}")
    with open(os.path.join(work, "cyclic", "summary.csv"), newline="") as f:
        rows = list(csv.DictReader(f))
    got = [(r["cyclic_load"], r["n_l"]) for r in rows]
    if got != [("0.3", "4.5"), ("0.4", "2.5"), ("0.1", "none in 40"), ("none", "none")]:
        sys.exit(f"plot_test: the cyclic summary's load and N_L: {got}")
    broken = os.path.join(work, "broken")
    write_cyclic_run(broken, 0.3, 4.5, with_cycle=False)
    r = plot(binary, os.path.join(work, "broken_out"), [broken], expect_failure=True)
    if r.returncode == 0 or "a cyclic run, missing columns cycle" not in r.stdout + r.stderr:
        sys.exit(f"plot_test: a cyclic series without its cycle column gave exit {r.returncode}:\n{r.stdout}{r.stderr}")


if __name__ == "__main__":
    main(*sys.argv[1:])
