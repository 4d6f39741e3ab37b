#!/usr/bin/python3
"""Chart of bench/stability_sweep.cpp's CSV: for each configuration, the runs' dt / dt_crit (log
axis) marked stable or blown up, and the bracket of the real limit. Usage:
  build/bench/quicksand_stability_sweep --csv docs/stability_sweep.csv
  bench/plot_stability_sweep.py docs/stability_sweep.csv docs/stability_sweep.png [TITLE]
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main(csv_path, png_path, title):
    rows = list(csv.DictReader(open(csv_path)))
    names = list(dict.fromkeys(r["configuration"] for r in rows))
    fig, ax = plt.subplots(figsize=(8, 0.7 * len(names) + 1.6))
    for y, name in enumerate(names):
        runs = [r for r in rows if r["configuration"] == name]
        stable = [float(r["dt_over_dt_crit"]) for r in runs if r["stable"] == "1"]
        unstable = [float(r["dt_over_dt_crit"]) for r in runs if r["stable"] != "1"]
        ax.scatter(stable, [y] * len(stable), marker="o", color="tab:green", zorder=3,
                   label="completed" if y == 0 else None)
        ax.scatter(unstable, [y] * len(unstable), marker="x", color="tab:red", zorder=3,
                   label="blew up (guard fired)" if y == 0 else None)
        below = max(s for s in stable if s < min(unstable))
        ax.annotate(f"limit {below:.2f}-{min(unstable):.2f}", (min(unstable), y),
                    xytext=(8, 6), textcoords="offset points", fontsize=8)
        ratio = float(runs[0]["dt_crit"]) / float(runs[0]["dt_crit_dry"])
        names[y] = f"{name}\n(dt_crit = {ratio:.3f} dry)"
    ax.axvline(1.0, color="k", lw=0.8, ls="--", label="dt_crit (estimate)")
    ax.axvline(3.0, color="grey", lw=0.8, ls=":", label="3 dt_crit (required bound)")
    ax.set_xscale("log")
    ax.set_yticks(range(len(names)), names, fontsize=8)
    ax.set_xlabel("dt / dt_crit")
    ax.set_title(title)
    ax.set_ylim(-1.1, len(names) - 0.5)  # room for the legend under the lowest row
    ax.legend(fontsize=8, loc="lower center", ncol=4)
    fig.tight_layout()
    fig.savefig(png_path, dpi=120)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2],
         sys.argv[3] if len(sys.argv) > 3 else "Dense 5 kPa packing, 3000-step runs through the run loop")
