#!/usr/bin/env python3
"""The critical Cn against grading (issue 19 part 4): table and chart from the run directories.

Each run directory is a `quicksand run` of a triaxial scene (compression/ then the undrained
shear), named <grading>_mu<mu0>_s<seed>, e.g. runs/grading/cu2.5_mu0.1_s1 (mu0 = 0.1, seed 1). The script reads
  compression/run.json  initial Cn and mechanical Cn, grains.measured (Cu), centre ratio, box
  compression/grains.csv the grains' radii (the solid fraction of the compressed sample)
  series.csv            the shear: peak q' and its eps_z, p' at the end (eps_z = 1%), liquefied?
  run.json, compression/run.json  timing.seconds (the cost)
and writes a markdown table of every run, the brackets per grading, and the chart.

The runs' summaries (one row a run: everything the tables and the chart use) can be kept in a CSV
file: `--summary FILE` writes every run read, and a CSV file given among the inputs adds its rows,
so that a grading can be added without rerunning the others (a run directory replaces a row of the
same grading, mu0, seed and tag, whatever the order given, but for the cost of a compression
continued from its own checkpoint: its run.json times the continuation only, so a summary's cost,
with the first leg added from its log, stays). docs/results/grading_runs.csv is the study's.

A run liquefies when p' falls below 10% of its peak so far by eps_z = 1% (docs/results.md). The critical
initial Cn of a grading lies between the highest Cn of a liquefying run and the lowest Cn of a
hardening one (the same for the mechanical Cn); the bracket is "overlapping" when the seeds
disagree (a liquefying run above a hardening one).

    /usr/bin/python3 bench/plot_grading_study.py docs/results/grading_runs.csv runs/grading \
        -o docs/results/grading_critical_cn.png --table runs/grading/table.md \
        --summary docs/results/grading_runs.csv
"""
import argparse
import csv
import glob
import json
import math
import os
import re
import sys

import numpy as np
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

NAME = re.compile(r"^(?P<grading>[^_]+)_mu(?P<mu0>[0-9.]+)_s(?P<seed>\d+)(?P<tag>_[a-z0-9]+)?$")


def read_vtp_arrays(path, names):
    """Named point arrays of a VTK XML file written binary, zlib-compressed, UInt64 headers."""
    import base64
    import struct
    import zlib
    txt = open(path).read()
    out = {}
    types = {"Int64": "<i8", "Float64": "<f8", "Int32": "<i4", "UInt8": "u1", "Float32": "<f4"}
    for m in re.finditer(r'<DataArray type="(\w+)" Name="(\w+)"[^>]*format="binary"[^>]*>\s*([A-Za-z0-9+/=]+)', txt):
        typ, name, b = m.groups()
        if name not in names:
            continue
        nb = struct.unpack("<Q", base64.b64decode(b[:32])[:8])[0]
        hb = (((3 + nb) * 8 + 2) // 3) * 4
        hdr = struct.unpack("<%dQ" % (3 + nb), base64.b64decode(b[:hb]))
        data = base64.b64decode(b[hb:])
        pos, raw = 0, b""
        for size in hdr[3:]:
            raw += zlib.decompress(data[pos:pos + size])
            pos += size
        out[name] = np.frombuffer(raw, dtype=types[typ])
    return out


def rattlers(run_dir):
    """Share of rattlers (fewer than 2 contacts, wall contacts counted: docs/physics.md section 4)
    by number and by mass in the compression's last snapshot; (None, None) without one."""
    snaps = sorted(glob.glob(os.path.join(run_dir, "compression", "snapshots", "*", "grains.vtp")))
    if not snaps:
        return None, None
    a = read_vtp_arrays(snaps[-1], {"coordination", "wall_contacts", "radius"})
    ratt = (a["coordination"] + a["wall_contacts"]) < 2
    m = a["radius"] ** 3
    return float(ratt.mean()), float(m[ratt].sum() / m.sum())


def read_series(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    cols = {k: np.array([float(r[k]) for r in rows]) for k in ("eps_z", "p_eff", "q_eff")}
    return cols


def read_run(d):
    m = NAME.match(os.path.basename(d.rstrip("/")))
    if not m:
        return None
    comp = os.path.join(d, "compression", "run.json")
    shear = os.path.join(d, "run.json")
    series = os.path.join(d, "series.csv")
    if not (os.path.exists(comp) and os.path.exists(shear) and os.path.exists(series)):
        return None
    cj = json.load(open(comp))
    sj = json.load(open(shear))
    if sj.get("outcome", {}).get("status") != "axial_strain":
        return None
    s = read_series(series)
    # below 10% of the peak so far: a dilating sample's start lies below 10% of its final peak
    below = np.nonzero(s["p_eff"] < 0.1 * np.maximum.accumulate(s["p_eff"]))[0]
    iq = int(np.argmax(s["q_eff"]))
    radii = []
    with open(os.path.join(d, "compression", "grains.csv")) as f:
        for r in csv.DictReader(f):
            radii.append(float(r["radius"]))
    box = cj["final"]["box"]
    solid = sum(4.0 / 3.0 * math.pi * r ** 3 for r in radii) / (box[0] * box[1] * box[2])
    meas = cj["grains"]["measured"]
    rn, rm = rattlers(d)
    return dict(
        extra=m["tag"][1:] if m["tag"] else "",
        rattlers_n=rn,
        rattlers_m=rm,
        grading=m["grading"],
        mu0=float(m["mu0"]),
        seed=int(m["seed"]),
        cu=meas["cu"],
        cn0=cj["final"]["coordination"],
        cn_mech0=cj["final"]["mechanical_coordination"],
        solid=solid,
        centre=cj["final"]["homogeneity"]["centre_ratio"],
        p_end=s["p_eff"][-1] / 1e3,
        q_peak=s["q_eff"][iq] / 1e3,
        q_peak_eps=s["eps_z"][iq],
        liquefied=len(below) > 0,
        eps_liq=(s["eps_z"][below[0]] * 100) if len(below) else None,
        comp_steps=cj["outcome"]["steps"],
        shear_steps=sj["outcome"]["steps"],
        dt_comp=cj["run"]["dt"],
        dt_shear=sj["run"]["dt"],
        seconds=cj["timing"]["seconds"] + sj["timing"]["seconds"],
        source="run directory " + os.path.basename(d.rstrip("/"))
        + (" (seconds: the compression's continuation only)" if continued(cj, d) else ""),
        continued=continued(cj, d),  # not a summary column: the merge's question
    )


def continued(compression_json, d):
    """Whether the compression continued its own checkpoint (--restart): its run.json's timing
    then counts only the continuation."""
    restart = compression_json["outcome"].get("restart")
    return bool(restart) and os.path.abspath(os.path.dirname(restart)) == os.path.abspath(os.path.join(d, "compression"))


# The summary's columns and their types; "source" says where a row's numbers came from. OPTIONAL
# cells may be empty (no snapshot for the rattlers, no liquefaction, a source without them).
FIELDS = (("grading", str), ("extra", str), ("mu0", float), ("seed", int), ("cu", float), ("cn0", float),
          ("cn_mech0", float), ("solid", float), ("centre", float), ("q_peak", float), ("q_peak_eps", float),
          ("p_end", float), ("liquefied", int), ("eps_liq", float), ("comp_steps", int), ("shear_steps", int),
          ("dt_comp", float), ("dt_shear", float), ("seconds", float), ("rattlers_n", float),
          ("rattlers_m", float), ("source", str))
OPTIONAL = {"extra", "solid", "eps_liq", "dt_shear", "rattlers_n", "rattlers_m", "source"}


def key_of(r):
    return (r["grading"], r["mu0"], r["seed"], r["extra"])


def read_summary(path):
    """The rows of a summary CSV written by --summary; an empty cell is None."""
    rows = []
    with open(path) as f:
        reader = csv.DictReader(f)
        missing = [k for k, _ in FIELDS if k not in (reader.fieldnames or [])]
        if missing:
            sys.exit(f"{path}: not a grading summary: no column {', '.join(missing)}")
        for n, row in enumerate(reader, start=2):
            empty = [k for k, _ in FIELDS if row[k] in ("", None) and k not in OPTIONAL]
            if row["liquefied"] == "1" and row["eps_liq"] in ("", None):
                empty.append("eps_liq (a liquefied run's)")
            if empty:
                sys.exit(f"{path}, line {n}: no value in column {', '.join(empty)}")
            try:
                r = {k: (typ(row[k]) if row[k] not in ("", None) else None) for k, typ in FIELDS}
            except ValueError as e:
                sys.exit(f"{path}, line {n}: {e}")
            if r["liquefied"] not in (0, 1):
                sys.exit(f"{path}, line {n}: column liquefied: expected 0 or 1, got {r['liquefied']}")
            r["liquefied"] = bool(r["liquefied"])
            r["extra"] = r["extra"] or ""
            rows.append(r)
    return rows


def write_summary(path, runs):
    with open(path, "w", newline="") as f:
        w = csv.writer(f, lineterminator="\n")
        w.writerow([k for k, _ in FIELDS])
        for r in runs:
            w.writerow(["" if r[k] is None else (int(r[k]) if k == "liquefied" else r[k]) for k, _ in FIELDS])


def g3(x):
    return f"{x:.2f}" if abs(x) < 1 else f"{x:.3g}"


def span(values):
    """min-max of values, 3 significant digits ("-" without any)."""
    if not values:
        return "-"
    lo, hi = f"{min(values):.3g}", f"{max(values):.3g}"
    return lo if lo == hi else f"{lo} to {hi}"


def brackets(runs, key):
    liq = [r[key] for r in runs if r["liquefied"]]
    hard = [r[key] for r in runs if not r["liquefied"]]
    hi_liq = max(liq) if liq else None
    lo_hard = min(hard) if hard else None
    return hi_liq, lo_hard


def critical_mu0(mliq, mhard):
    """The mu0 bracket from the mu0 of the liquefying and the hardening runs: "a - b" where every
    seed agrees, else the mu0 at which the seeds split and the nearest ones on which they agree."""
    if not (mliq and mhard):
        return "open"
    split = sorted(set(mliq) & set(mhard))
    if not split and max(mhard) > min(mliq):
        return f"inverted ({min(mliq):g} liquefies, {max(mhard):g} hardens)"
    if not split:
        return f"{max(mhard):g} - {min(mliq):g}"
    agreed = [f"{max(m for m in mhard if m < split[0]):g} hardens"] if min(mhard) < split[0] else []
    agreed += [f"{min(m for m in mliq if m > split[-1]):g} liquefies"] if max(mliq) > split[-1] else []
    return f"{', '.join(f'{m:g}' for m in split)} (seeds split" + "".join("; " + a for a in agreed) + ")"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("inputs", nargs="+", help="run directories, folders holding them, or summary CSV files")
    ap.add_argument("-o", "--output", default="docs/results/grading_critical_cn.png")
    ap.add_argument("--table", help="write the markdown tables here (default: stdout)")
    ap.add_argument("--summary", help="write every run's summary row to this CSV file")
    args = ap.parse_args()

    # the summaries first, the run directories over them; a continued run's cost stays the
    # summary's, whose first leg came from its log (the directory's run.json has only the last)
    summaries = [r for path in args.inputs if path.endswith(".csv") for r in read_summary(path)]
    by_key = {key_of(r): r for r in summaries}
    for path in (p for p in args.inputs if not p.endswith(".csv")):
        dirs = [path] if os.path.exists(os.path.join(path, "run.json")) else sorted(glob.glob(os.path.join(path, "*")))
        for r in (read_run(d) for d in dirs if os.path.isdir(d)):
            if not r:
                continue
            kept = by_key.get(key_of(r))
            if kept and r["continued"]:
                r["seconds"], r["source"] = kept["seconds"], kept["source"]
            by_key[key_of(r)] = r
    runs = list(by_key.values())
    if not runs:
        sys.exit("no finished runs found in " + ", ".join(args.inputs))
    if args.summary:
        write_summary(args.summary, sorted(runs, key=key_of))
    # runs with a tag (a directory named ..._s1_undamped) are shown apart: listed and drawn, left
    # out of the brackets
    extras = [r for r in runs if r["extra"]]
    runs = [r for r in runs if not r["extra"]]
    gradings = sorted({r["grading"] for r in runs + extras},
                      key=lambda g: np.mean([r["cu"] for r in runs + extras if r["grading"] == g]))
    order = lambda r: (gradings.index(r["grading"]), -r["mu0"], r["seed"])  # noqa: E731
    runs.sort(key=order)
    extras.sort(key=order)

    def table(rows):
        lines = []
        lines.append("| grading | Cu measured | seed | mu0 | initial Cn (mech) | solid fraction | peak q (kPa) at eps_z "
                     "| p' at 1% (kPa) | liquefied? (eps_z where p' < 10% of its peak so far) | centre ratio "
                     "| steps compression / shear | rattlers by number / mass | wall time (s, one thread) |")
        lines.append("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
        for r in rows:
            liq = f"yes ({r['eps_liq']:.2f}%)" if r["liquefied"] else "no"
            solid = "-" if r["solid"] is None else f"{r['solid']:.3f}"
            pend = g3(r["p_end"])
            steps = f"{r['comp_steps']/1e3:.0f} k / {r['shear_steps']/1e3:.0f} k"
            secs = f"{r['seconds']:.0f}"
            ratt = "-" if r["rattlers_n"] is None else f"{r['rattlers_n']:.2f} / {r['rattlers_m']:.2f}"
            label = r["grading"] + (f" ({r['extra']})" if r["extra"] else "")
            lines.append(
                f"| {label} | {r['cu']:.2f} | {r['seed']} | {r['mu0']:g} | {r['cn0']:.2f} ({r['cn_mech0']:.2f}) "
                f"| {solid} | {g3(r['q_peak'])} at {r['q_peak_eps']:.1e} | {pend} | {liq} "
                f"| {r['centre']:.2f} | {steps} | {ratt} | {secs} |")
        return lines

    out = table(runs)
    if extras:
        out += ["", "Apart (not in the brackets):", ""] + table(extras)
    out.append("")
    out.append("| grading | Cu measured (seeds) | dt compression / shear (s) | critical initial Cn | critical mechanical Cn "
               "| critical mu0 | seeds agree at each mu0? |")
    out.append("|---|---|---|---|---|---|---|")
    summary = {}
    for g in gradings:
        rs = [r for r in runs if r["grading"] == g]
        if not rs:
            continue
        cus = sorted({round(r["cu"], 2) for r in rs})
        b0 = brackets(rs, "cn0")
        bm = brackets(rs, "cn_mech0")
        mliq = [r["mu0"] for r in rs if r["liquefied"]]
        mhard = [r["mu0"] for r in rs if not r["liquefied"]]
        agree = (not mliq or not mhard) or (min(mliq) > max(mhard))
        summary[g] = (b0, bm, agree)

        def fmt(b):
            lo, hi = b
            if lo is None:
                return f"below {hi:.2f} (no run liquefied)"
            if hi is None:
                return f"above {lo:.2f} (no run hardened)"
            return f"{lo:.2f} - {hi:.2f}" + (" (overlap)" if lo > hi else "")
        mu_txt = critical_mu0(mliq, mhard)
        dt_txt = " / ".join(span([r[k] for r in rs if r[k]]) for k in ("dt_comp", "dt_shear"))
        out.append(f"| {g} | {', '.join(f'{c:.2f}' for c in cus)} | {dt_txt} | {fmt(b0)} "
                   f"| {fmt(bm)} | {mu_txt} | {'yes' if agree else 'no'} |")
    text = "\n".join(out) + "\n"
    if args.table:
        with open(args.table, "w") as f:
            f.write(text)
    else:
        print(text)

    # The chart: initial Cn (left) and mechanical Cn (right) against the measured Cu.
    fig, axes = plt.subplots(1, 3, figsize=(15, 5.0), sharex=True)
    mu_colours = {0.2: "#d62728", 0.15: "#ff7f0e", 0.125: "#bcbd22", 0.1: "#2ca02c", 0.075: "#17becf",
                  0.05: "#1f77b4", 0.0: "#9467bd"}
    panels = ((axes[0], "cn0", "initial Cn (rattlers counted)"),
              (axes[1], "cn_mech0", "initial mechanical Cn (rattlers left out)"),
              (axes[2], "solid", "solid fraction of the compressed sample"))
    for ax, key, title in panels:
        for g in gradings:
            rs = [r for r in runs if r["grading"] == g]
            if not rs or any(r[key] is None for r in rs):
                continue
            cu = np.mean([r["cu"] for r in rs])
            lo, hi = brackets(rs, key)
            if lo is not None and hi is not None:
                a, b = min(lo, hi), max(lo, hi)
                ax.fill_between([cu - 0.12, cu + 0.12], a, b, color="0.8" if lo <= hi else "#f4b6b6",
                                zorder=0, lw=0)
                ax.plot([cu - 0.14, cu + 0.14], [lo, lo], color="#d62728", lw=1.2, zorder=1)
                ax.plot([cu - 0.14, cu + 0.14], [hi, hi], color="#1f77b4", lw=1.2, zorder=1)
            for r in [e for e in extras if e["grading"] == g and e[key] is not None]:
                x = r["cu"] + (r["seed"] - 2) * 0.03 + 0.1
                c = "0.55"
                mk = dict(marker="x", s=30, color=c, lw=1.4) if r["liquefied"] else \
                    dict(marker="o", s=26, facecolors="none", edgecolors=c, lw=1.2)
                ax.scatter(x, r[key], zorder=2, **mk)
            for r in rs:
                if r[key] is None:
                    continue
                x = r["cu"] + (r["seed"] - 2) * 0.03
                c = mu_colours.get(r["mu0"], "k")
                if r["liquefied"]:
                    ax.scatter(x, r[key], marker="x", s=46, color=c, lw=1.8, zorder=3)
                else:
                    ax.scatter(x, r[key], marker="o", s=40, facecolors="none", edgecolors=c, lw=1.6, zorder=3)
        ax.set_title(title, fontsize=11)
        ax.set_xlabel("coefficient of uniformity Cu = D60 / D10 (measured)")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("Cn at the end of the compression")
    axes[1].set_ylabel("mechanical Cn at the end of the compression")
    axes[2].set_ylabel("solid fraction (grain volume / box)")
    # legend: markers for the outcome, colours for mu0
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch
    mus = sorted({r["mu0"] for r in runs}, reverse=True)
    handles = [Line2D([], [], marker="x", ls="", color="k", mew=1.8, label="liquefied"),
               Line2D([], [], marker="o", ls="", mfc="none", mec="k", mew=1.6, label="hardened"),
               Patch(color="0.8", label="critical bracket"),
               Line2D([], [], color="#d62728", lw=1.2, label="highest liquefying"),
               Line2D([], [], color="#1f77b4", lw=1.2, label="lowest hardening"),
               Patch(color="#f4b6b6", label="seeds overlap")]
    if extras:
        handles.append(Line2D([], [], marker="o", ls="", mfc="none", mec="0.55", mew=1.2,
                              label="grey, offset right: " + " / ".join(sorted({e["extra"] for e in extras}))
                              + " (apart)"))
    handles += [Line2D([], [], marker="s", ls="", color=mu_colours.get(m, "k"), label=f"mu0 = {m:g}") for m in mus]
    fig.legend(handles=handles, loc="lower center", ncol=(len(handles) + 1) // 2, fontsize=8.5, frameon=False,
               bbox_to_anchor=(0.5, 0.0))
    fig.suptitle("Critical initial Cn against grading: 2000 grains, undrained (Kw 10 MPa, Nc 33), seeds 1-3"
                 + ("; grey: apart" if extras else ""), fontsize=11.5)
    fig.tight_layout(rect=(0, 0.1, 1, 0.95))
    os.makedirs(os.path.dirname(os.path.abspath(args.output)), exist_ok=True)
    fig.savefig(args.output, dpi=130)
    print(f"wrote {args.output}", file=sys.stderr)


if __name__ == "__main__":
    main()
