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
import shutil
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


def read_csv(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def write_csv(path, rows):
    """Rows of dicts with the first row's columns."""
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, list(rows[0].keys()), lineterminator="\n")
        w.writeheader()
        w.writerows(rows)


def write_run(path, p_eff, continued=False):
    """A run directory with what the script reads: a shear whose p' follows p_eff (Pa) to eps_z = 1%;
    `continued`: its compression continued its own checkpoint."""
    os.makedirs(os.path.join(path, "compression"), exist_ok=True)
    final = {"box": [0.01, 0.01, 0.01], "coordination": 4.0, "mechanical_coordination": 4.2,
             "homogeneity": {"centre_ratio": 1.0}}
    stage = {"outcome": {"steps": 1000, "status": "axial_strain"}, "run": {"dt": 1e-7}, "timing": {"seconds": 1.0}}
    outcome = dict(stage["outcome"], restart=os.path.join(path, "compression", "checkpoint.h5")) if continued else None
    with open(os.path.join(path, "compression", "run.json"), "w") as f:
        json.dump(dict(stage, final=final, grains={"measured": {"cu": 1.4}}, **({"outcome": outcome} if outcome else {})), f)
    with open(os.path.join(path, "run.json"), "w") as f:
        json.dump(stage, f)
    with open(os.path.join(path, "compression", "grains.csv"), "w") as f:
        f.write("id,radius\n0,1e-3\n")
    with open(os.path.join(path, "series.csv"), "w") as f:
        f.write("eps_z,p_eff,q_eff\n")
        for k, p in enumerate(p_eff):
            f.write(f"{0.01 * k / (len(p_eff) - 1)},{p},{p}\n")


def hand_made_runs(src, work):
    """p' below 10% of its peak so far: a dilating sample (5 -> 60 kPa) has not liquefied, though its
    start lies below 10% of its final peak; one that falls from 8 to 0.5 kPa has, at the fall. A
    compression continued from its own checkpoint keeps the cost a summary gave it (its run.json
    has the continuation's only); any other row of a summary gives way to the run directory,
    whichever input comes first."""
    runs = os.path.join(work, "runs")
    write_run(os.path.join(runs, "x_mu0.05_s1"), [5e3, 20e3, 40e3, 60e3])
    write_run(os.path.join(runs, "x_mu0.15_s1"), [5e3, 8e3, 2e3, 0.5e3, 0.4e3], continued=True)
    summary = os.path.join(work, "dilating.csv")
    p = run_script(src, runs, "-o", os.path.join(work, "dilating.png"), "--summary", summary)
    if p.returncode != 0:
        fail(f"plot_grading_study.py on hand-made runs exited {p.returncode}: {p.stderr}")
    rows = read_csv(summary)
    got = {r["mu0"]: (r["liquefied"], r["eps_liq"]) for r in rows}
    if got.get("0.05", ("?",))[0] != "0" or got.get("0.15") != ("1", "0.75"):
        fail(f"liquefied (and where, %) of the dilating and the collapsing run: {got}, expected 0 and 1 at 0.75")
    write_csv(summary, [dict(r, seconds="999.0", source="first leg from its log") if r["mu0"] == "0.15"
                        else dict(r, seconds="555.0") for r in rows])  # stale: the directory's replaces it
    merged = os.path.join(work, "merged.csv")
    p = run_script(src, runs, summary, "-o", os.path.join(work, "merged.png"), "--summary", merged)
    costs = {r["mu0"]: r["seconds"] for r in read_csv(merged)}
    if p.returncode != 0 or costs != {"0.05": "2.0", "0.15": "999.0"}:
        fail(f"merging run directories over a summary gave exit {p.returncode}, costs {costs}: expected the "
             f"continued run's 999.0 kept, the other's 2.0 from its directory\n{p.stderr}")


def main():
    src, work = sys.argv[1], sys.argv[2]
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    stored = os.path.join(src, "docs", "results", "grading_runs.csv")
    table, chart, summary = (os.path.join(work, n) for n in ("table.md", "chart.png", "summary.csv"))
    p = run_script(src, stored, "-o", chart, "--table", table, "--summary", summary)
    if p.returncode != 0:
        fail(f"plot_grading_study.py exited {p.returncode}: {p.stderr}")
    if not os.path.exists(chart) or os.path.getsize(chart) < 10000:
        fail(f"no chart written at {chart}")

    def table_rows(text):
        return [line for line in text.splitlines() if line.startswith("| ") and "---" not in line]
    rows, documented = table_rows(open(table).read()), table_rows(docs_section(src))
    if len(rows) < 10:
        fail(f"the script printed only {len(rows)} table rows")
    if sorted(rows) != sorted(documented):
        fail("docs/results.md's grading tables differ from the stored summary's:\n  missing: "
             + "\n  ".join(r for r in rows if r not in documented) + "\n  not in the summary: "
             + "\n  ".join(r for r in documented if r not in rows))

    if open(summary, "rb").read() != open(stored, "rb").read():
        fail("the summary written back differs from docs/results/grading_runs.csv")

    stored_rows = read_csv(stored)

    def write_changed(name, change):
        """The stored rows with the first one changed (a column it drops is dropped from all)."""
        path = os.path.join(work, name)
        first = change(dict(stored_rows[0]))
        write_csv(path, [first] + [{c: r[c] for c in first} for r in stored_rows[1:]])
        return path, run_script(src, path, "-o", os.path.join(work, name + ".png"))

    def without_mech(r):
        del r["cn_mech0"]
        return r
    broken, p = write_changed("broken.csv", without_mech)
    if p.returncode == 0 or broken not in p.stderr or "cn_mech0" not in p.stderr:
        fail(f"a summary without cn_mech0 gave exit {p.returncode} and: {p.stderr.strip()}")
    blank, p = write_changed("blank.csv", lambda r: dict(r, cu=""))
    if p.returncode == 0 or f"{blank}, line 2" not in p.stderr or "cu" not in p.stderr:
        fail(f"a summary with an empty cu cell gave exit {p.returncode} and: {p.stderr.strip()}")
    hand_made_runs(src, work)
    print("grading_table_test: passed")


if __name__ == "__main__":
    main()
