"""The study's chart: each variant's error against its cost (PNG, matplotlib)."""
import os
import sys

from study_scene import fmt_value

LABEL = {"dt": "dt_safety", "kw": "Kw (Pa)", "nc": "Nc", "skin": "skin / R_min", "n": "N",
         "volume": "undrained by"}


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
    what = {"dt": "the finest dt_safety", "n": "the largest N",
            "volume": "the pore-water constraint"}.get(knob, "the scene's value (sensitivity)")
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
