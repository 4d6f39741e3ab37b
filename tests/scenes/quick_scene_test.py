#!/usr/bin/env python3
"""A shipped quick scene run end to end with `quicksand run`, its outcome asserted: what
docs/results.md reports for it (seed 1), with margins a wrong model would miss.

usage: quick_scene_test.py QUICKSAND SCENES_DIR NAME WORKDIR [FROM_RUN]

NAME is a scene of scenes/quick/ (without .toml); FROM_RUN a run directory whose compressed
sample the scene shares (`--from`, for the scenes that say so). The run goes to WORKDIR/NAME.

Expected (p'_0 the effective stress at the shear's start, 5 kPa; measured values of seed 1 in
brackets):
- compress (500 grains, mu0 = 0, plain servo run): at equilibrium, every wall within 1% of 5 kPa.
- loose (mu0 = 0.2): liquefies, p' after its peak below 1% of it [0.00], u_b above 0.95 p [1.02],
  Cn below a fifth of its start [3.68 -> 0.09].
- mu0_0.15: liquefies as the loose sample [p' 0.00 kPa, u_b 1.02 p].
- mu0_0.1: hardens, p' at eps_z = 1% above 1.2 p'_0 [7.1 kPa; 12.6 kPa in a build with fused
  multiply-add: this sample lies near the critical Cn, where the strength gained varies from one
  realization to another], never below 0.9 p'_0, u_b below 0.5 p [0.23].
- mu0_0.05: hardens more, p' at 1% above 4 p'_0 [40.4 kPa], u_b below 0.1 p [0.03].
- locked (Nc = 1, the loose sample's): volumetric locking, q at 1% above 10 p'_0 [119 kPa] where
  the loose sample liquefies.
- cyclic (mu0_0.1's sample, stress-controlled at CSR 0.3, 500 Hz): liquefies by p' (below 5% of
  sigma'_c) after N_L in [2, 10] cycles [4.46]; p' at the end of every whole cycle below the one
  before (the water's pressure ratchets up), and the walls' deviator reaches at least 80% of
  q_cyc = 2 CSR sigma'_c in the first cycle.
Held (the compressed sample continued dry from its checkpoint for 6000 steps with every wall
fixed, at the shear's friction mu = 0.2; docs/results.md, "Are the compressed samples static?"):
mu0_0.1 is static, p' above 0.98 p'_0 [0.994]; mu0_0.15 nearly, above 0.85 p'_0 [0.947]; the
loose sample, compressed at mu0 = mu, collapses, p' below 0.01 p'_0 [0.00002].
Every triaxial scene: the compression at equilibrium, its central cube's p' within 15% of the
mean of the 3x3x3 windows' and within 25% of the whole sample's, and the band along the walls
carrying 0.75-1 of the whole sample's p' (the flat walls' band carries less, so the interior more:
tests/acceptance/triaxial_test.cpp, expect_homogeneous); the shear to eps_z = 1%.
Exit 0 when all hold.
"""
import csv
import json
import os
import shutil
import subprocess
import sys

failures = []
# scenes/quick/cyclic.toml's load and the cycles to liquefaction it must take (measured: 4.46).
CYCLIC_CSR = 0.3
CYCLIC_N_L = (2.0, 10.0)


def check(ok, what):
    if not ok:
        failures.append(what)


def rows(path):
    with open(path) as f:
        return [{k: float(v) for k, v in r.items()} for r in csv.DictReader(f)]


def record(run_dir):
    with open(os.path.join(run_dir, "run.json")) as f:
        return json.load(f)


def liquefied(series):
    """p' after its peak falls below 1% of the peak, and the water carries the total stress."""
    peak = max(range(len(series)), key=lambda k: series[k]["p_eff"])
    after = min(r["p_eff"] for r in series[peak:])
    check(after < 0.01 * series[peak]["p_eff"], f"p' after its peak {series[peak]['p_eff']:.1f} Pa fell only to {after:.1f} Pa")
    ratio = max(r["u_b"] / r["p"] for r in series)
    check(ratio > 0.95, f"u_b reached only {ratio:.3f} p")


def hardened(series, p_end_over_start, max_u_over_p):
    start, end = series[0]["p_eff"], series[-1]["p_eff"]
    check(end > p_end_over_start * start, f"p' at the end {end:.0f} Pa is not above {p_end_over_start} x {start:.0f} Pa")
    lowest = min(r["p_eff"] for r in series)
    check(lowest > 0.9 * start, f"p' fell to {lowest:.0f} Pa from {start:.0f} Pa")
    ratio = max(r["u_b"] / r["p"] for r in series)
    check(ratio < max_u_over_p, f"u_b reached {ratio:.3f} p (at most {max_u_over_p} p expected)")


def triaxial_common(run_dir, centre_tolerance):
    shear = record(run_dir)
    compression = record(os.path.dirname(shear["triaxial"]["compressed_sample"]))  # own or --from
    check(compression["outcome"]["status"] == "equilibrium", f"compression: {compression['outcome']['message']}")
    homogeneity = compression["final"]["homogeneity"]
    centre = homogeneity["centre_ratio"]
    check(centre is not None and abs(centre - 1.0) <= centre_tolerance,
          f"the central cube carries {centre} of the whole sample's p' (tolerance {centre_tolerance})")
    # The interior against its own windows, apart from the walls' band (tests/acceptance/triaxial_test.cpp)
    interior = homogeneity["p_eff_centre"] / (sum(homogeneity["window_p_eff"]) / len(homogeneity["window_p_eff"]))
    check(abs(interior - 1.0) <= 0.15, f"the central cube carries {interior:.3f} of the windows' mean p' (tolerance 0.15)")
    band = homogeneity["band_ratio"]
    check(0.75 < band < 1.0, f"the band along the walls carries {band:.3f} of the whole sample's p' (expected 0.75-1)")
    check(shear["outcome"]["status"] == "axial_strain", f"shear: {shear['outcome']['message']}")
    series = rows(os.path.join(run_dir, "series.csv"))
    check(series[-1]["eps_z"] >= 0.01, f"the shear ended at eps_z = {series[-1]['eps_z']}")
    return series


def cyclic(run_dir):
    shear = record(run_dir)
    check(shear["outcome"]["status"] == "liquefied", f"cyclic: {shear['outcome']['message']}")
    if shear["outcome"]["status"] != "liquefied":
        return
    n_l = shear["cyclic"]["cycles_to_liquefaction"]
    check(shear["cyclic"]["criterion"] == "p_eff", f"cyclic: liquefied by {shear['cyclic']['criterion']}, not p'")
    check(CYCLIC_N_L[0] <= n_l <= CYCLIC_N_L[1], f"cyclic: N_L = {n_l:.3g}, expected in {CYCLIC_N_L}")
    series = rows(os.path.join(run_dir, "series.csv"))
    ends = [min(series, key=lambda r: abs(r["cycle"] - n)) for n in range(1, int(n_l) + 1)]
    p_ends = [series[0]["p_eff"]] + [r["p_eff"] for r in ends]
    check(all(b < a for a, b in zip(p_ends, p_ends[1:])), f"cyclic: p' at the whole cycles {p_ends} does not fall")
    sigma = shear["triaxial"]["stress"]
    q_cyc = 2.0 * CYCLIC_CSR * sigma
    first = [r for r in series if r["cycle"] <= 1.0]
    q_top = max(0.5 * (r["sigma_z_min"] + r["sigma_z_max"]) - 0.5 * (r["sigma_x_min"] + r["sigma_x_max"]) for r in first)
    check(q_top >= 0.8 * q_cyc, f"cyclic: the deviator reached {q_top:.0f} Pa in the first cycle, q_cyc = {q_cyc:.0f} Pa")


# p' of the held sample after 6000 steps over its start: (lowest, highest) allowed.
HOLD_RATIO = {"loose": (0.0, 0.01), "mu0_0.15": (0.85, 1.01), "mu0_0.1": (0.98, 1.01)}


def hold(exe, scene_path, run_dir, name):
    """The compressed sample held between fixed walls at the shear's friction: the scene's
    [grains] and [material] (the shear's mu) in a plain scene."""
    import tomlkit
    with open(scene_path) as f:
        scene = tomlkit.parse(f.read())
    hold_doc = tomlkit.document()
    for section in ("grains", "material"):
        hold_doc[section] = scene[section]
    hold_doc.update(tomlkit.parse('[walls]\nall = { control = "fixed" }\n[run]\nsteps = 6000\n'
                                  '[output]\ninterval = 1000\n'))
    text = tomlkit.dumps(hold_doc)
    held = run_dir + "_held"
    shutil.rmtree(held, ignore_errors=True)
    os.makedirs(held)
    hold_scene = os.path.join(held, "hold.toml")
    with open(hold_scene, "w") as f:
        f.write(text)
    cmd = [exe, "-j", "1", "run", hold_scene, "-o", os.path.join(held, "run"),
           "--restart", os.path.join(run_dir, "compression", "checkpoint.h5")]
    run = subprocess.run(cmd, capture_output=True, text=True)
    check(run.returncode == 0, f"{' '.join(cmd)}: exit {run.returncode}\n{run.stderr[-2000:]}")
    if run.returncode != 0:
        return
    series = rows(os.path.join(held, "run", "series.csv"))
    ratio = series[-1]["p_eff"] / series[0]["p_eff"]
    lo, hi = HOLD_RATIO[name]
    check(lo <= ratio <= hi, f"held at mu = {scene['material']['mu']}: p' went to {ratio:.4g} of its start, "
          f"expected [{lo}, {hi}]")


def expect(name, run_dir):
    if name == "compress":
        r = record(run_dir)
        check(r["outcome"]["status"] == "equilibrium", f"compress: {r['outcome']['message']}")
        for w, sigma in enumerate(r["final"]["wall_stress"]):
            check(abs(sigma - 5e3) <= 0.01 * 5e3, f"wall {w} at {sigma:.0f} Pa, not within 1% of 5 kPa")
        return
    if name == "cyclic":
        cyclic(run_dir)
        return
    series = triaxial_common(run_dir, 0.25)
    if name in ("loose", "mu0_0.15"):
        liquefied(series)
        if name == "loose":
            check(series[-1]["cn"] < 0.2 * series[0]["cn"], f"Cn went from {series[0]['cn']} to {series[-1]['cn']} only")
    elif name == "mu0_0.1":
        hardened(series, 1.2, 0.5)
    elif name == "mu0_0.05":
        hardened(series, 4.0, 0.1)
    elif name == "locked":
        q_end, start = series[-1]["q"], series[0]["p_eff"]
        check(q_end > 10.0 * start, f"Nc = 1: q at the end {q_end:.0f} Pa is not above 10 x {start:.0f} Pa (no locking)")
    else:
        failures.append(f"no expected outcome for the scene '{name}': add one here")


def main():
    exe, scenes, name, work = sys.argv[1:5]
    sample = sys.argv[5] if len(sys.argv) > 5 else None
    run_dir = os.path.join(work, name)
    shutil.rmtree(run_dir, ignore_errors=True)
    cmd = [exe, "-j", "1", "run", os.path.join(scenes, "quick", name + ".toml"), "-o", run_dir]
    if sample:
        cmd += ["--from", sample]
    run = subprocess.run(cmd, capture_output=True, text=True)
    check(run.returncode == 0, f"{' '.join(cmd)}: exit {run.returncode}\n{run.stdout[-2000:]}{run.stderr[-2000:]}")
    if run.returncode == 0:
        expect(name, run_dir)
        if name in HOLD_RATIO:
            hold(exe, os.path.join(scenes, "quick", name + ".toml"), run_dir, name)
    for f in failures:
        print(f"FAIL: {name}: {f}")
    print("FAIL" if failures else f"quick scene {name}: passed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
