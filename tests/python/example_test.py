#!/usr/bin/env python3
"""examples/python/liquefaction.py run as a test: it shears the quick loose sample of a
`quicksand run` (the quick_scene.loose fixture) from Python, and what its callback recorded must
be that run's own series, bit for bit, up to the liquefaction it stopped at.

usage: example_test.py EXAMPLE CLI_RUN OUT   (PYTHONPATH holds build/python)
"""
import csv
import os
import subprocess
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.image  # noqa: E402

EXAMPLE, CLI_RUN, OUT = sys.argv[1:4]
LIQUEFIED_BELOW = 0.05  # p' / sigma_c at which the example stops
SIGMA_C = 5e3  # Pa, scenes/quick/loose.toml's confining stress


def fail(why):
    print(f"example_test: FAILED: {why}")
    sys.exit(1)


def rows(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def main():
    r = subprocess.run([sys.executable, EXAMPLE, "--from", CLI_RUN, "-o", OUT, "--every", "100",
                        "--liquefied-below", str(LIQUEFIED_BELOW)], capture_output=True, text=True)
    print(r.stdout + r.stderr[-2000:])
    if r.returncode != 0:
        fail(f"the example exited {r.returncode}")
    recorded = rows(os.path.join(OUT, "python_path.csv"))
    if len(recorded) < 10:
        fail(f"{len(recorded)} callback rows: expected at least 10 before liquefaction")
    threshold, last = LIQUEFIED_BELOW * SIGMA_C, recorded[-1]
    if not float(last["p_eff"]) < threshold or any(float(x["p_eff"]) < threshold for x in recorded[:-1]):
        fail("the callback did not stop at the first row below the liquefaction threshold")
    # The command's run of the same scene went on past it: every callback row at a step that run
    # wrote a row for holds the same values (17 digits in series.csv, repr here).
    series = {int(float(x["step"])): x for x in rows(os.path.join(CLI_RUN, "series.csv"))}
    matched = 0
    for x in recorded:
        step = int(x["step"])
        if step not in series:
            continue
        matched += 1
        for column in ("eps_z", "p_eff", "q_eff", "u_b"):
            if float(x[column]) != float(series[step][column]):
                fail(f"step {step}: {column} {x[column]} from Python, {series[step][column]} from quicksand run")
    if matched < 5:
        fail(f"only {matched} callback rows fall on rows of {CLI_RUN}/series.csv")
    # The example's own series.csv is the command's up to the stop (its last row is the stop's).
    with open(os.path.join(OUT, "series.csv")) as f, open(os.path.join(CLI_RUN, "series.csv")) as g:
        mine, theirs = f.read().splitlines(), g.read().splitlines()
    if mine[:-1] != theirs[:len(mine) - 1]:
        fail("the example's series.csv differs from the command's before the stop")
    image = matplotlib.image.imread(os.path.join(OUT, "python_path.png"))
    if image.shape[0] < 300 or image.shape[1] < 800 or image[..., :3].std() < 0.05:
        fail(f"python_path.png is blank or small ({image.shape})")
    print(f"example_test: passed ({len(recorded)} callback rows, {matched} equal to quicksand run's series, "
          f"stopped at p' = {float(last['p_eff']):.1f} Pa < {threshold:.0f} Pa)")


if __name__ == "__main__":
    main()
