"""The study's chart: each variant's error against its cost (PNG, matplotlib)."""
import os
import sys

from study_scene import fmt_value

LABEL = {"dt": "dt_safety", "kw": "Kw (Pa)", "nc": "Nc", "skin": "skin / R_min", "n": "N",
         "volume": "undrained by", "k": "K (m/s)"}


def point_label(knob, row):
    label = f"{LABEL[knob].split(' ')[0]} {fmt_value(knob, row['value'])}"
    if row.get("seed") is not None and knob == "n":
        label += f" s{row['seed']}"
    return label + (" (ref)" if row["reference"] else "")


def chart(knob, rows, path):
    """Error against cost, twice: wall seconds (what a user waits; carries the machine's load) and
    grain-steps (exact, the same on any machine)."""
    try:
        import matplotlib
    except ImportError:
        print(f"quicksand study: {path}: not drawn: {sys.executable} has no matplotlib "
              "(Debian: python3-matplotlib)", file=sys.stderr)
        return
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ok = [r for r in rows if r.get("path_error") is not None and r.get("wall_s") is not None]
    bad = [r for r in rows if r["status"] != "ok" and r.get("wall_s") is not None]
    if not ok and not bad:
        print(f"quicksand study: {path}: not drawn: no variant has a cost", file=sys.stderr)
        return
    ok.sort(key=lambda r: r["value"])   # the line joins the knob's values in order
    top = max([r["path_error"] for r in ok] + [0.01]) * 1.15
    stage = "compression + shear" if knob == "n" else "the shear"
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.8), dpi=120, sharey=True)
    for ax, key, xlabel in ((axes[0], "wall_s", f"wall seconds of {stage}"),
                            (axes[1], "grain_steps", f"grain-steps of {stage}")):
        cost_panel(ax, knob, ok, [r for r in bad if r.get(key)], key, top)
        ax.set_xlabel("cost: " + xlabel)
    if top > 0.2:   # errors over orders of magnitude: linear below 0.1%, logarithmic above
        axes[0].set_yscale("symlog", linthresh=1e-3)
        axes[0].set_ylim(bottom=0, top=top * 3)
    else:
        axes[0].set_ylim(bottom=0, top=top * 1.1)
    what = {"dt": "the finest dt_safety", "n": "the largest N", "volume": "the pore-water constraint",
            "k": "the undrained parts (K = 0)"}.get(knob, "the scene's value (sensitivity)")
    axes[0].set_ylabel("q-p' path distance / confining stress")
    fig.suptitle(f"{LABEL[knob]}: error against {what}")
    axes[0].legend(fontsize="small")
    fig.tight_layout()
    fig.savefig(path + ".partial.png")
    os.replace(path + ".partial.png", path)
    plt.close(fig)
    print(path)


def cost_panel(ax, knob, ok, bad, key, top):
    xs = [r[key] for r in ok]
    ax.plot(xs, [r["path_error"] for r in ok], "o" if knob == "n" else "o-", color="C0",
            label="finished")
    for k, r in enumerate(ok):
        ax.annotate(point_label(knob, r).split(" ", 1)[1], (r[key], r["path_error"]),
                    textcoords="offset points", xytext=(5, 5 if k % 2 == 0 else -12),
                    fontsize="small")
    for k, r in enumerate(bad):   # labels stacked: failures often cost the same
        ax.plot([r[key]], [top], "x", color="C3", markersize=10)
        ax.annotate(f"{fmt_value(knob, r['value'])}: {r['status']}", (r[key], top),
                    textcoords="offset points", xytext=(8, -14 - 11 * k), fontsize="small",
                    color="C3")
    if bad:
        ax.plot([], [], "x", color="C3", label="failed (drawn at the top)")
    ax.axhline(0.01, color="grey", linestyle=":", label="1% of the confining stress")
    if any(r[key] > 0 for r in ok + bad):
        ax.set_xscale("log")
    ax.grid(True, which="both", alpha=0.3)


def drainage_chart(rows, path, consolidation=None):
    """Knob k: the liquefaction strain and p' at the end against the conductivity, the undrained
    variant (K = 0) as a line, the runs that never liquefied as open markers at the top. With
    `consolidation` = (c_w / H_dr^2 per unit K, strain rate), a top axis gives the time factor
    T_L = c_w t_L / H_dr^2 that the water's own consolidation reaches by the undrained variant's
    liquefaction (t_L its eps_liq over the strain rate)."""
    try:
        import matplotlib
    except ImportError:
        print(f"quicksand study: {path}: not drawn: {sys.executable} has no matplotlib", file=sys.stderr)
        return
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ok = sorted((r for r in rows if r["status"] == "ok" and r.get("eps_z_end") is not None),
                key=lambda r: r["value"])
    drained = [r for r in ok if r["value"] > 0]
    undrained = next((r for r in ok if r["value"] == 0), None)
    if not drained:
        print(f"quicksand study: {path}: not drawn: no drained variant finished", file=sys.stderr)
        return
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.5), dpi=120)
    ks = [r["value"] for r in drained]
    top = max([r["eps_z_end"] for r in ok]) * 100
    liq = [(r["value"], 100 * r["eps_liq"]) for r in drained if r.get("eps_liq") is not None]
    none = [r["value"] for r in drained if r.get("eps_liq") is None]
    axes[0].plot([k for k, _ in liq], [e for _, e in liq], "o-", color="C0", label="liquefied at")
    if none:
        axes[0].plot(none, [top] * len(none), "o", mfc="none", color="C0", label="not liquefied by the end")
    if undrained is not None and undrained.get("eps_liq") is not None:
        axes[0].axhline(100 * undrained["eps_liq"], color="grey", linestyle="--", label="undrained (K = 0)")
    axes[0].set_ylabel("axial strain where p' < 10% of its peak (%)")
    axes[1].plot(ks, [r["p_end_kPa"] for r in drained], "o-", color="C1", label="p' at the end")
    if undrained is not None:
        axes[1].axhline(undrained["p_end_kPa"], color="grey", linestyle="--", label="undrained (K = 0)")
    axes[1].set_ylabel("p' at eps_z = 1% or the run's end (kPa)")
    t_liq = (undrained["eps_liq"] / consolidation[1]
             if consolidation and undrained is not None and undrained.get("eps_liq") else None)
    for ax in axes:
        ax.set_xscale("log")
        ax.set_xlabel("hydraulic conductivity K (m/s), z walls drained")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize="small")
        if t_liq:
            factor = consolidation[0] * t_liq
            top_axis = ax.secondary_xaxis("top", functions=(lambda k: k * factor, lambda t: t / factor))
            top_axis.set_xlabel("T_L = c_w t_L / H_dr^2 (the water's, by the undrained liquefaction)")
    fig.suptitle("partially drained shear: from undrained to drained")
    fig.tight_layout()
    fig.savefig(path + ".partial.png")
    os.replace(path + ".partial.png", path)
    plt.close(fig)
    print(path)
