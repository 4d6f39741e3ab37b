#!/usr/bin/python3
"""The post-liquefaction study of docs/results.md ("Past liquefaction"): the quick loose and dense
samples sheared undrained to 20% on a remeshed pore mesh and on the mesh built once. Four panels
against the axial strain: p' and q, the bulk pore pressure u_b over the confining stress, the
sample's dilation from the walls against the pore cells', and the coordination number. Usage:
  bench/plot_post_liquefaction.py OUT.png LABEL=RUN_DIR ...
e.g. loose=runs/post_liquefaction/loose "loose, fixed mesh"=runs/post_liquefaction/loose_fixed_mesh
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def series(run_dir):
    rows = list(csv.DictReader(open(f"{run_dir}/series.csv")))
    if not rows:
        sys.exit(f"{run_dir}/series.csv: no rows")
    return {k: [float(r[k]) for r in rows] for k in rows[0]}


def main(png_path, runs):
    fig, ax = plt.subplots(2, 2, figsize=(12, 8))
    for label, run_dir in runs:
        col = series(run_dir)
        eps = [100 * e for e in col["eps_z"]]
        dashed = "fixed" in label
        style = {"ls": "--" if dashed else "-", "lw": 1.0 if dashed else 1.5}
        line = ax[0][0].plot(eps, [v / 1e3 for v in col["p_eff"]], label=f"{label}: p'", **style)[0]
        ax[0][0].plot(eps, [v / 1e3 for v in col["q"]], color=line.get_color(), alpha=0.5,
                      label=f"{label}: q", ls=":")
        ax[0][1].plot(eps, [v / 5e3 for v in col["u_b"]], color=line.get_color(), label=label, **style)
        ax[1][0].plot(eps, [-100 * v for v in col["eps_v"]], color=line.get_color(),
                      label=f"{label}: walls", **style)
        ax[1][0].plot(eps, [-100 * v for v in col["eps_v_cells"]], color=line.get_color(), alpha=0.5,
                      ls=":", label=f"{label}: pore cells")
        ax[1][1].plot(eps, col["cn"], color=line.get_color(), label=label, **style)
    ax[0][0].set_ylabel("kPa")
    ax[0][0].set_yscale("symlog", linthresh=0.1)
    ax[0][1].set_ylabel("u_b / 5 kPa")
    ax[1][0].set_ylabel("dilation, %")
    ax[1][1].set_ylabel("coordination number Cn")
    for row in ax:
        for a in row:
            a.set_xlabel("axial strain eps_z, %")
            a.grid(alpha=0.3)
            a.legend(fontsize=7)
    fig.suptitle("Quick samples (2000 grains, Kw = 10 MPa, Nc = 33) sheared undrained to 20%: "
                 "remeshed pore mesh (solid) and the mesh built once (dashed)")
    fig.tight_layout()
    fig.savefig(png_path, dpi=110)


if __name__ == "__main__":
    if len(sys.argv) < 3 or any("=" not in a for a in sys.argv[2:]):
        sys.exit(__doc__)
    main(sys.argv[1], [tuple(a.split("=", 1)) for a in sys.argv[2:]])
