#!/usr/bin/python3
"""Chart of a large-strain run's series.csv (scenes/studies/large_strain.toml): stresses and the bulk
pore pressure, the sample's and the pore cells' volumetric strain, and the inverted cells, against
the axial strain. Usage:
  build/apps/quicksand run scenes/studies/large_strain.toml -o /tmp/large_strain
  bench/plot_large_strain.py /tmp/large_strain/series.csv docs/large_strain.png
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(csv_path, png_path):
    rows = list(csv.DictReader(open(csv_path)))
    col = {k: [float(r[k]) for r in rows] for k in rows[0]}
    eps = [100 * e for e in col["eps_z"]]
    fig, ax = plt.subplots(1, 3, figsize=(13, 4))
    for key, label in (("p_eff", "p'"), ("q", "q"), ("p", "p (total)"), ("u_b", "u_b")):
        ax[0].plot(eps, [v / 1e3 for v in col[key]], label=label)
    ax[0].set_ylabel("kPa")
    ax[0].legend(fontsize=8)
    ax[1].plot(eps, [-100 * v for v in col["eps_v"]], label="sample (walls)")
    ax[1].plot(eps, [-100 * v for v in col["eps_v_cells"]], label="pore cells")
    ax[1].set_ylabel("dilation, %")
    ax[1].legend(fontsize=8)
    ax[2].plot(eps, col["inverted_cells"])
    ax[2].set_ylabel("inverted cells (V <= 0)")
    for a in ax:
        a.set_xlabel("axial strain eps_z, %")
        a.grid(alpha=0.3)
    fig.suptitle("Dense 5 kPa packing, 2000 grains, Kw = 10 MPa, Nc = 33: axial compression to 20%")
    fig.tight_layout()
    fig.savefig(png_path, dpi=110)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
