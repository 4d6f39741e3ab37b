#!/usr/bin/env python3
"""The grading study's tables in docs/results.md are what bench/plot_grading_study.py makes of the
study's stored summary, docs/results/grading_runs.csv (a test against stored output): every table
row the script prints is in the docs' section, the script writes the summary back byte for byte,
a summary missing a column is refused naming the file and the column, and a run liquefies when
its p' falls below 10% of its peak so far (not of its final peak).

    grading_table_test.py SOURCE_DIR WORK_DIR
"""
import csv
import json
import os
import subprocess
import sys

SECTION = "## The critical Cn against grading (beyond the paper)"


def fail(msg):
    print("FAIL: " + msg)
    sys.exit(1)


def run_script(src, *args):
    return subprocess.run([sys.executable, os.path.join(src, "bench", "plot_grading_study.py"), *args],
                          capture_output=True, text=True)


def docs_section(src):
    text = open(os.path.join(src, "docs", "results.md")).read()
    if SECTION not in text:
        fail(f"docs/results.md has no section '{SECTION}'")
    body = text.split(SECTION, 1)[1]
    return body.split("\n## ", 1)[0]


def write_run(path, p_eff):
    """A run directory with what the script reads: a shear whose p' follows p_eff (Pa) to eps_z = 1%."""
    os.makedirs(os.path.join(path, "compression"), exist_ok=True)
    final = {"box": [0.01, 0.01, 0.01], "coordination": 4.0, "mechanical_coordination": 4.2,
             "homogeneity": {"centre_ratio": 1.0}}
    stage = {"outcome": {"steps": 1000, "status": "axial_strain"}, "run": {"dt": 1e-7}, "timing": {"seconds": 1.0}}
    with open(os.path.join(path, "compression", "run.json"), "w") as f:
        json.dump(dict(stage, final=final, grains={"measured": {"cu": 1.4}}), f)
    with open(os.path.join(path, "run.json"), "w") as f:
        json.dump(stage, f)
    with open(os.path.join(path, "compression", "grains.csv"), "w") as f:
        f.write("id,radius\n0,1e-3\n")
    with open(os.path.join(path, "series.csv"), "w") as f:
        f.write("eps_z,p_eff,q_eff\n")
        for k, p in enumerate(p_eff):
            f.write(f"{0.01 * k / (len(p_eff) - 1)},{p},{p}\n")


def liquefaction_is_against_the_peak_so_far(src, work):
    """p' below 10% of its peak so far: a dilating sample (5 -> 60 kPa) has not liquefied, though its
    start lies below 10% of its final peak; one that falls from 8 to 0.5 kPa has, at the fall."""
    runs = os.path.join(work, "runs")
    write_run(os.path.join(runs, "x_mu0.05_s1"), [5e3, 20e3, 40e3, 60e3])
    write_run(os.path.join(runs, "x_mu0.15_s1"), [5e3, 8e3, 2e3, 0.5e3, 0.4e3])
    summary = os.path.join(work, "dilating.csv")
    p = run_script(src, runs, "-o", os.path.join(work, "dilating.png"), "--summary", summary)
    if p.returncode != 0:
        fail(f"plot_grading_study.py on hand-made runs exited {p.returncode}: {p.stderr}")
    with open(summary) as f:
        got = {r["mu0"]: (r["liquefied"], r["eps_liq"]) for r in csv.DictReader(f)}
    if got.get("0.05", ("?",))[0] != "0" or got.get("0.15") != ("1", "0.75"):
        fail(f"liquefied (and where, %) of the dilating and the collapsing run: {got}, expected 0 and 1 at 0.75")


def main():
    src, work = sys.argv[1], sys.argv[2]
    os.makedirs(work, exist_ok=True)
    stored = os.path.join(src, "docs", "results", "grading_runs.csv")
    table, chart, summary = (os.path.join(work, n) for n in ("table.md", "chart.png", "summary.csv"))
    p = run_script(src, stored, "-o", chart, "--table", table, "--summary", summary)
    if p.returncode != 0:
        fail(f"plot_grading_study.py exited {p.returncode}: {p.stderr}")
    if not os.path.exists(chart) or os.path.getsize(chart) < 10000:
        fail(f"no chart written at {chart}")

    section = docs_section(src)
    rows = [line for line in open(table).read().splitlines() if line.startswith("| ") and "---" not in line]
    if len(rows) < 10:
        fail(f"the script printed only {len(rows)} table rows")
    missing = [r for r in rows if r not in section]
    if missing:
        fail("docs/results.md's grading section lacks these rows of the stored summary's tables:\n  "
             + "\n  ".join(missing))

    if open(summary, "rb").read() != open(stored, "rb").read():
        fail("the summary written back differs from docs/results/grading_runs.csv")

    lines = open(stored).read().splitlines()
    header = lines[0].split(",")
    col = header.index("cn_mech0")
    broken = os.path.join(work, "broken.csv")
    with open(broken, "w") as f:
        for line in lines:
            f.write(",".join(c for i, c in enumerate(line.split(",")) if i != col) + "\n")
    p = run_script(src, broken, "-o", os.path.join(work, "broken.png"))
    if p.returncode == 0 or broken not in p.stderr or "cn_mech0" not in p.stderr:
        fail(f"a summary without cn_mech0 gave exit {p.returncode} and: {p.stderr.strip()}")
    liquefaction_is_against_the_peak_so_far(src, work)
    print("grading_table_test: passed")


if __name__ == "__main__":
    main()
