"""Plots of triaxial runs (docs/physics.md sections 4-5) from their series.csv, one legend entry per run:
q against p' with the total stress path, p' and q against eps_z, Cn against eps_z, eps_v against
eps_z; and summary.md / summary.csv, a row per run with the numbers that matter (docs/results.md's
tables). Where some runs are cyclic shears (run.json's triaxial.mode), also cyclic_paths.png (the
signed deviator sigma_z - sigma_x against p', and p' against the cycles) and liquefaction_curve.png
(CSR or strain amplitude against the cycles to liquefaction N_L, log N, one line per label: runs
given the same label, e.g. three seeds of one sample, make one curve). Run by `quicksand plot`
(which embeds this file); matplotlib's Agg backend needs no display.

usage: plot_runs.py OUT_DIR RUN_DIR[=LABEL] ...
"""
import csv
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402

from liquefaction import liquefaction_strain  # noqa: E402

COLUMNS = ("eps_z", "eps_v", "eps_v_cells", "p", "q", "p_eff", "q_eff", "u_b", "cn", "cn_mech")


def read_run(spec):
    path, _, label = spec.partition("=")
    series = os.path.join(path, "series.csv")
    try:
        with open(series, newline="") as f:
            rows = list(csv.DictReader(f))
    except OSError as e:
        sys.exit(f"quicksand plot: {series}: cannot read it ({e.strerror}): expected a run directory")
    if not rows:
        sys.exit(f"quicksand plot: {series}: no rows")
    missing = [c for c in COLUMNS if c not in rows[0]]
    if missing:
        sys.exit(f"quicksand plot: {series}: missing columns {', '.join(missing)}")
    data = {c: [float(r[c]) for r in rows] for c in COLUMNS}
    data["cyclic"] = cyclic_record(path)
    if data["cyclic"]:
        missing = [c for c in CYCLIC_COLUMNS if c not in rows[0]]
        if missing:
            sys.exit(f"quicksand plot: {series}: a cyclic run, missing columns {', '.join(missing)}")
        data["cycle"] = [float(r["cycle"]) for r in rows]
        # The signed deviator: the walls' axial stress less their lateral mean (u is isotropic, so
        # it is the effective one too), negative in the extension half-cycles.
        data["q_signed"] = [1e-3 * (0.5 * (float(r["sigma_z_min"]) + float(r["sigma_z_max"])) -
                                    0.25 * sum(float(r[c]) for c in ("sigma_x_min", "sigma_x_max", "sigma_y_min", "sigma_y_max")))
                            for r in rows]
    # Strains in per cent, stresses in kPa: the paper's axes.
    for c in ("eps_z", "eps_v", "eps_v_cells"):
        data[c] = [100.0 * v for v in data[c]]
    for c in ("p", "q", "p_eff", "q_eff", "u_b"):
        data[c] = [1e-3 * v for v in data[c]]
    data["sample"] = compressed_sample(path)
    return label or os.path.basename(os.path.normpath(path)), data


CYCLIC_COLUMNS = ("cycle", "sigma_x_min", "sigma_x_max", "sigma_y_min", "sigma_y_max", "sigma_z_min", "sigma_z_max")


def cyclic_record(path):
    """A cyclic shear's settings and end from its run.json ({} for any other run): the load's
    amplitude (CSR, or eps_z's under strain control), N at the stop, N_L (None: not liquefied)."""
    try:
        with open(os.path.join(path, "run.json")) as f:
            info = json.load(f)
    except (OSError, ValueError):
        return {}
    settings = info.get("triaxial", {}).get("cyclic")
    end = info.get("cyclic")
    if not settings or not end:
        return {}
    stress = settings["control"] == "stress"
    return {"control": settings["control"], "amplitude": settings["csr"] if stress else settings["strain_amplitude"],
            "cycles": end["cycles"], "n_l": end["cycles_to_liquefaction"], "criterion": end["criterion"]}


def compressed_sample(path):
    """The compressed sample's final measures (`final` of its run.json: homogeneity, mobilised
    contacts): the run's own compression/ stage, else the sample a triaxial run sheared (run.json's
    triaxial.compressed_sample, unless that is the run's own checkpoint: a continued shear), else
    the run itself when it is no shear; {} where there is none."""
    def load(run_json):
        try:
            with open(run_json) as f:
                return json.load(f)
        except (OSError, ValueError):
            return {}
    final = lambda info: info.get("final", {})
    own = load(os.path.join(path, "compression", "run.json"))
    if own:
        return final(own)
    info = load(os.path.join(path, "run.json"))
    if "triaxial" not in info:
        return final(info)
    sample = os.path.dirname(info["triaxial"].get("compressed_sample", ""))
    if sample and os.path.abspath(sample) != os.path.abspath(path):
        return final(load(os.path.join(sample, "run.json")))
    return {}


def mobilised_share(sample):
    """The share of the compressed sample's grain contacts at their friction or rolling cap (None
    for samples written before the count existed)."""
    m = sample.get("mobilised_contacts")
    return m["either"] / m["contacts"] if m and m["contacts"] else None


# Runs whose stress scales differ by more than this get a second panel for the small ones: a
# liquefying sample (p' of a few kPa) drawn beside a hardening one (100 kPa) is a line in the corner.
SCALE_RATIO = 10.0


def stress_scale(data):
    return max(max(data[c]) for c in ("p_eff", "q_eff", "p", "q"))


def figure(out_dir, name, runs, draw, xlabel, ylabel, title, styles, scaled=False):
    """One colour and one legend entry per run; `styles` says what each line style shows. With
    `scaled` (a stress plot) and runs whose stress scales differ by more than SCALE_RATIO, a second
    panel draws the runs below 1/SCALE_RATIO of the largest scale on their own axes."""
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    coloured = [(label, data, colours[k % len(colours)]) for k, (label, data) in enumerate(runs)]
    panels = [(coloured, title)]
    if scaled and len(runs) > 1:
        scales = [stress_scale(data) for _, data in runs]
        if max(scales) > SCALE_RATIO * min(scales):
            small = [run for run, scale in zip(coloured, scales) if scale * SCALE_RATIO < max(scales)]
            panels.append((small, f"{title}: the runs below 1/{SCALE_RATIO:g} of the largest"))
    fig, axes = plt.subplots(1, len(panels), figsize=(6.4 * len(panels), 4.8), dpi=120, squeeze=False)
    for ax, (shown, heading) in zip(axes[0], panels):
        for _, data, colour in shown:
            draw(ax, data, colour)
        by_run = ax.legend([Line2D([], [], color=colour) for _, _, colour in shown],
                           [label for label, _, _ in shown], fontsize="small", loc="upper right")
        ax.add_artist(by_run)
        ax.legend([Line2D([], [], color="grey", linestyle=style) for style, _ in styles],
                  [what for _, what in styles], fontsize="small", loc="upper left")
        ax.set_xlabel(xlabel)
        ax.set_ylabel(ylabel)
        ax.set_title(heading, fontsize="medium")
        ax.grid(True, alpha=0.3)
    save(fig, out_dir, name, f" (two panels: the runs' stress scales differ more than {SCALE_RATIO:g}x)" if len(panels) > 1 else "")


SUMMARY = [
    ("run", "run"), ("cn0", "initial Cn"), ("cn_mech0", "initial mechanical Cn"),
    ("peak_q", "peak q (kPa)"), ("peak_q_eps_z", "eps_z at peak q (%)"),
    ("p0", "p' start (kPa)"), ("p_peak", "p' peak (kPa)"), ("p_low", "p' lowest (kPa)"),
    ("p_end", "p' end (kPa)"), ("q_end", "q end (kPa)"),
    ("eps_liq", "eps_z where p' < 10% of peak (%)"), ("ub_max", "max u_b / p"),
    ("cn_end", "final Cn"), ("eps_v_cells", "max eps_v cells (%)"), ("eps_v", "max eps_v walls (%)"),
    ("eps_z_end", "last eps_z (%)"),
    ("centre_ratio", "sample: central p' / whole"), ("window_spread", "sample: p' spread over 3x3x3 windows"),
    ("mobilised", "sample: contacts at their friction or rolling cap"),
    ("cyclic_load", "cyclic: CSR (stress) or eps_z amplitude (strain)"), ("n_l", "cyclic: cycles to liquefaction N_L"),
]


def summarise(label, d):
    """The numbers docs/results.md quotes for one run (strains in %, stresses in kPa)."""
    k = max(range(len(d["q_eff"])), key=lambda i: d["q_eff"][i])
    peak = max(d["p_eff"])
    return {
        "run": label, "cn0": d["cn"][0], "cn_mech0": d["cn_mech"][0],
        "peak_q": d["q_eff"][k], "peak_q_eps_z": d["eps_z"][k],
        "p0": d["p_eff"][0], "p_peak": peak, "p_low": min(d["p_eff"]), "p_end": d["p_eff"][-1],
        "q_end": d["q_eff"][-1], "eps_liq": liquefaction_strain(d["eps_z"], d["p_eff"]),
        "ub_max": max((u / p for u, p in zip(d["u_b"], d["p"]) if p > 0), default=0.0),
        "cn_end": d["cn"][-1], "eps_v_cells": max(abs(v) for v in d["eps_v_cells"]),
        "eps_v": max(abs(v) for v in d["eps_v"]), "eps_z_end": d["eps_z"][-1],
        "centre_ratio": d["sample"].get("homogeneity", {}).get("centre_ratio"),
        "window_spread": d["sample"].get("homogeneity", {}).get("window_spread"),
        "mobilised": mobilised_share(d["sample"]),
        "cyclic_load": d["cyclic"].get("amplitude"),
        "n_l": d["cyclic"].get("n_l") if d["cyclic"].get("n_l") is not None else
               (f"none in {d['cyclic']['cycles']:.3g}" if d["cyclic"] else None),
    }


def write_summary(out_dir, runs):
    rows = [summarise(label, data) for label, data in runs]
    fmt = lambda v: "none" if v is None else (v if isinstance(v, str) else f"{v:.4g}")
    for name, write in (("summary.csv", write_csv), ("summary.md", write_markdown)):
        path = os.path.join(out_dir, name)
        with open(path + ".partial", "w", newline="") as f:
            write(f, rows, fmt)
        os.replace(path + ".partial", path)
        print(path)


def write_csv(f, rows, fmt):
    w = csv.writer(f)
    w.writerow([key for key, _ in SUMMARY])
    for r in rows:
        w.writerow([fmt(r[key]) for key, _ in SUMMARY])


def write_markdown(f, rows, fmt):
    f.write("| " + " | ".join(title for _, title in SUMMARY) + " |\n")
    f.write("|" + "---|" * len(SUMMARY) + "\n")
    for r in rows:
        f.write("| " + " | ".join(fmt(r[key]) for key, _ in SUMMARY) + " |\n")


def main(argv):
    if len(argv) < 3:
        sys.exit(__doc__)
    out_dir = argv[1]
    os.makedirs(out_dir, exist_ok=True)
    runs = [read_run(spec) for spec in argv[2:]]

    def stress_path(ax, d, colour):
        ax.plot(d["p_eff"], d["q_eff"], color=colour)
        ax.plot(d["p"], d["q"], color=colour, linestyle="--", alpha=0.6)

    def stress_strain(ax, d, colour):
        ax.plot(d["eps_z"], d["p_eff"], color=colour)
        ax.plot(d["eps_z"], d["q_eff"], color=colour, linestyle="--")

    def coordination(ax, d, colour):
        ax.plot(d["eps_z"], d["cn"], color=colour)
        ax.plot(d["eps_z"], d["cn_mech"], color=colour, linestyle=":")

    def volumetric(ax, d, colour):
        ax.plot(d["eps_z"], d["eps_v_cells"], color=colour)
        ax.plot(d["eps_z"], d["eps_v"], color=colour, linestyle="--", alpha=0.6)

    figure(out_dir, "q_p.png", runs, stress_path, "mean stress p', p (kPa)", "deviatoric stress q (kPa)",
           "Stress paths", [("-", "effective (p', q)"), ("--", "total (p, q)")], scaled=True)
    figure(out_dir, "stress_strain.png", runs, stress_strain, "axial strain eps_z (%)",
           "p', q (kPa)", "Effective mean and deviatoric stress", [("-", "p'"), ("--", "q")], scaled=True)
    figure(out_dir, "coordination.png", runs, coordination, "axial strain eps_z (%)",
           "coordination number", "Coordination number",
           [("-", "Cn"), (":", "mechanical Cn (rattlers out)")])
    figure(out_dir, "volumetric.png", runs, volumetric, "axial strain eps_z (%)",
           "volumetric strain eps_v (%, compression positive)", "Volumetric strain",
           [("-", "Delaunay cells"), ("--", "walls")])
    cyclic = [(label, data) for label, data in runs if data["cyclic"]]
    if cyclic:
        cyclic_paths(out_dir, cyclic)
        liquefaction_curve(out_dir, cyclic)
    write_summary(out_dir, runs)


def save(fig, out_dir, name, note=""):
    path = os.path.join(out_dir, name)
    fig.tight_layout()
    fig.savefig(path + ".partial.png")
    os.replace(path + ".partial.png", path)  # a reader never sees half a file
    plt.close(fig)
    print(path + note)


def cyclic_paths(out_dir, runs):
    """The butterfly: sigma_z - sigma_x against p', and p' against the cycles, one colour a run."""
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    fig, (path_ax, decay_ax) = plt.subplots(1, 2, figsize=(12.8, 4.8), dpi=120)
    for k, (label, d) in enumerate(runs):
        colour = colours[k % len(colours)]
        path_ax.plot(d["p_eff"], d["q_signed"], color=colour, linewidth=0.8, label=label)
        decay_ax.plot(d["cycle"], d["p_eff"], color=colour, linewidth=0.8, label=label)
    path_ax.set_xlabel("mean effective stress p' (kPa)")
    path_ax.set_ylabel("sigma_z - sigma_x (kPa, compression positive)")
    path_ax.set_title("Cyclic stress paths", fontsize="medium")
    decay_ax.set_xlabel("cycles N")
    decay_ax.set_ylabel("p' (kPa)")
    decay_ax.set_title("p' cycle by cycle", fontsize="medium")
    for ax in (path_ax, decay_ax):
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize="small", loc="best")
    save(fig, out_dir, "cyclic_paths.png")


def liquefaction_curve(out_dir, runs):
    """The load against N_L, log N: filled markers where it liquefied, open ones with an arrow at
    the cycles run where it did not; a line through each label's median N_L per load."""
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    labels = list(dict.fromkeys(label for label, _ in runs))
    controls = {d["cyclic"]["control"] for _, d in runs}
    fig, ax = plt.subplots(figsize=(7.2, 4.8), dpi=120)
    arrow = 1.6  # a run-out's arrow reaches this factor past the cycles it ran
    for k, label in enumerate(labels):
        colour = colours[k % len(colours)]
        points = [d["cyclic"] for l, d in runs if l == label]
        done = [(c["n_l"], c["amplitude"]) for c in points if c["n_l"] is not None]
        runout = [(c["cycles"], c["amplitude"]) for c in points if c["n_l"] is None]
        if done:
            ax.plot(*zip(*done), "o", color=colour, label=f"{label}: liquefied")
            by_load = {}
            for n, a in done:
                by_load.setdefault(a, []).append(n)
            medians = sorted((a, sorted(ns)[len(ns) // 2]) for a, ns in by_load.items())
            ax.plot([n for _, n in medians], [a for a, _ in medians], "-", color=colour, alpha=0.6)
        if runout:
            ax.plot(*zip(*runout), "o", markerfacecolor="none", color=colour, label=f"{label}: not liquefied")
            for n, a in runout:
                ax.annotate("", xy=(n * arrow, a), xytext=(n, a), arrowprops={"arrowstyle": "->", "color": colour})
    ax.set_xscale("log")
    ax.set_xlim(right=1.2 * arrow * max(d["cyclic"]["cycles"] for _, d in runs))  # the arrows inside
    ax.set_xlabel("cycles to liquefaction N_L")
    ax.set_ylabel("CSR = q_cyc / (2 sigma'_c)" if controls == {"stress"} else "cyclic load (CSR, or eps_z amplitude)")
    ax.set_title("Liquefaction resistance", fontsize="medium")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize="small", loc="best")
    save(fig, out_dir, "liquefaction_curve.png")


if __name__ == "__main__":
    main(sys.argv)
