#!/usr/bin/python3
"""Degree of consolidation of the lattice column against Terzaghi's curve, from the run directories
that `Drainage.ConsolidationOfALatticeColumnAgainstTerzaghi` leaves (docs/physics.md, "Drainage"):
U = 1 - u_b / u_b,sealed against T_v = c_v t / H^2, c_v = (K / gamma_w) / (1 / Kw + 1 / M), M from
the dry column's settlement under the same load, H the hull's height (the held lattice's grains).
Usage:
  ctest --test-dir build -R Drainage.Consolidation
  bench/plot_terzaghi.py /tmp/quicksand-drainage-test-terzaghi docs/results/terzaghi_lattice.png
"""
import csv
import json
import math
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

GAMMA_W = 9810.0  # the water's unit weight (N/m^3)


def series(path):
    rows = list(csv.DictReader(open(path)))
    return {k: [float(r[k]) for r in rows] for k in rows[0]}


def terzaghi(tv):
    """Degree of consolidation with one drained face."""
    rest = sum(2.0 / m ** 2 * math.exp(-m * m * tv) for m in (math.pi * (2 * k + 1) / 2 for k in range(200)))
    return 1.0 - rest


def main(prefix, png):
    dry, sealed, drained = (series(f"{prefix}-{name}/series.csv") for name in ("dry", "sealed", "drained"))
    z = [float(r["z"]) for r in csv.DictReader(open(f"{prefix}-hold/grains.csv"))]
    height = max(z) - min(z)
    h0 = dry["lz"][0]
    modulus = (dry["sigma_z_max"][-1] - dry["sigma_z_max"][0]) / ((h0 - dry["lz"][-1]) / h0)
    water = json.load(open(f"{prefix}-drained/run.json"))["pore_water"]  # the test's K (m/s) and Kw (Pa)
    cv = (water["hydraulic_conductivity"] / GAMMA_W) / (1.0 / water["kw"] + 1.0 / modulus)
    t0 = drained["time"][0]
    tv = [cv * (t - t0) / height ** 2 for t in drained["time"]]
    degree = [1.0 - d / s if s > 0 else 0.0 for d, s in zip(drained["u_b"], sealed["u_b"])]
    fig, ax = plt.subplots(figsize=(6, 4))
    end = min(2.0, tv[-1])
    curve = [end * k / 400 for k in range(1, 401)]
    ax.plot(curve, [terzaghi(t) for t in curve], color="black", label="Terzaghi, one drained face")
    every = max(1, len(tv) // 60)  # about 60 markers, so that the curve shows between them
    ax.plot(tv[::every], degree[::every], "o", markersize=3, color="tab:blue",
            label="DEM lattice column (2592 grains, Nc = 8)")
    ax.set_xlabel("time factor T_v = c_v t / H^2")
    ax.set_ylabel("degree of consolidation U")
    ax.set_xlim(0, end)
    ax.set_ylim(0, 1.05)
    ax.grid(alpha=0.3)
    ax.legend(loc="lower right", fontsize=8)
    ax.set_title(f"K = {water['hydraulic_conductivity']:.3g} m/s, M = {modulus / 1e9:.2f} GPa, "
                 f"c_v = {cv:.3g} m^2/s, H = {1e3 * height:.1f} mm", fontsize=9)
    fig.tight_layout()
    fig.savefig(png, dpi=120)


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
