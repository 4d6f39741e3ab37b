#!/usr/bin/env python3
"""The grading study's tables in docs/results.md are what bench/plot_grading_study.py makes of the
study's stored summary, docs/results/grading_runs.csv (a test against stored output): every table
row the script prints is in the docs' section, the script writes the summary back byte for byte,
and a summary missing a column is refused naming the file and the column.

    grading_table_test.py SOURCE_DIR WORK_DIR
"""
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
    print("grading_table_test: passed")


if __name__ == "__main__":
    main()
