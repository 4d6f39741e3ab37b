#!/usr/bin/python3
"""Speed against accuracy of the undrained triaxial shear, one knob at a time (issue 6).

Shears one compressed sample (a run directory of scenes/quick/loose.toml) with variants of the
scene that change only one knob, and charts the cost (wall seconds) against the error of each
variant. docs/speed-accuracy.md, "Speed against accuracy: dt, Kw, Nc", states the metrics and the
findings.

usage:
  python3 bench/speed_accuracy.py --knob dt|kw|nc --sample RUN_DIR -o OUT_DIR
                                  [--quicksand BIN] [--scene SCENE] [--values V ...] [--rerun]

  --sample RUN_DIR  a run of scenes/quick/loose.toml (`quicksand run scenes/quick/loose.toml -o
                    RUN_DIR`): its compressed sample RUN_DIR/compression/checkpoint.h5 is sheared
                    by every variant (`quicksand run VARIANT.toml -o ... --from RUN_DIR`); its own
                    shear (RUN_DIR/series.csv, run.json) is used as the variant equal to the scene
                    (dt_safety 0.3, Kw 10 MPa, Nc 33) instead of running that one again
  --knob dt         [run] dt_safety = 0.05 0.1 0.3 0.6 1.0; reference: 0.05 (the finest)
  --knob kw         [pore_water] kw = 0 1e6 1e7 1e8 Pa; reference: the scene's 1e7 (sensitivity:
                    there is no "finer" Kw)
  --knob nc         [pore_water] cells_per_part = 3 10 33 100; reference: the scene's 33
                    (sensitivity)
  --values V ...    other values of the knob (the reference is then the smallest dt_safety, or the
                    scene's own Kw / Nc, which is added if missing)
  --rerun           run variants again whose run directory already holds a finished run.json

Writes OUT_DIR/<knob>.csv (a row per variant), OUT_DIR/<knob>.png (wall seconds, log scale,
against the q-p' path distance; failed variants drawn as crosses at the top), the variant scenes
OUT_DIR/<knob>/scenes/*.toml, their runs OUT_DIR/<knob>/runs/*, and `quicksand plot` of all the
variants that finished in OUT_DIR/<knob>/plots/.

Metrics, each against the reference variant R, on p' = p_eff and q = q_eff of series.csv
(Christoffersen stress of the contacts), eps_z from the walls:
  path_error   mean over 200 eps_z points evenly in [0, E] of sqrt(dp'^2 + dq^2) / sigma_c, with
               sigma_c the confining stress (compression.stress, 5 kPa), E = 1% or the smaller of
               the two runs' last eps_z, p' and q linearly interpolated in eps_z
  peak_q       max q over the run (kPa), and its difference from R's
  p_end        p' at eps_z = 1% (interpolated; the last row where the run ended earlier), and its
               difference from R's
  max_eps_v    max |eps_v_cells| over the rows (the pore cells' volumetric strain), and R's minus it

Exit codes: 0 done (failed variants are rows with status "blew up" / "failed", not an error),
2 bad input (the message names the file).
"""
import argparse
import csv
import json
import math
import os
import re
import shutil
import subprocess
import sys
import time

DEFAULT_VALUES = {
    "dt": [0.05, 0.1, 0.3, 0.6, 1.0],
    "kw": [0.0, 1e6, 1e7, 1e8],
    "nc": [3, 10, 33, 100],
}
# Where each knob lives in the scene, and the default a scene without the key gets.
KNOB_KEY = {"dt": ("run", "dt_safety", 0.3), "kw": ("pore_water", "kw", 10e6),
            "nc": ("pore_water", "cells_per_part", 33)}
GRID_POINTS = 200
EPS_END = 0.01

FIELDS = ["knob", "value", "reference", "status", "exit_code", "wall_s", "steps", "grains",
          "grain_steps", "dt_s", "eps_z_end", "path_error", "peak_q_kPa", "peak_q_diff_kPa",
          "p_end_kPa", "p_end_diff_kPa", "max_eps_v_cells", "max_eps_v_cells_diff", "run_dir",
          "message"]


def fail(message):
    print(f"speed_accuracy: {message}", file=sys.stderr)
    sys.exit(2)


def fmt_value(knob, v):
    if knob == "nc":
        return str(int(v))
    if knob == "kw":
        return f"{v:.0e}".replace("+0", "").replace("+", "") if v else "0"
    return f"{v:g}"


def set_key(text, section, key, value):
    """The scene text with `key = value` in [section]: the line replaced, or added to the section,
    or the section appended. Only this key changes."""
    lines = text.splitlines()
    start = None
    for i, line in enumerate(lines):
        if re.match(rf"^\s*\[{re.escape(section)}\]", line):
            start = i
            break
    if start is None:
        return text.rstrip("\n") + f"\n\n[{section}]\n{key} = {value}\n"
    end = len(lines)
    for j in range(start + 1, len(lines)):
        if re.match(r"^\s*\[", lines[j]):
            end = j
            break
    for j in range(start + 1, end):
        m = re.match(rf"^(\s*){re.escape(key)}\s*=\s*[^#]*?(\s*#.*)?$", lines[j])
        if m:
            lines[j] = f"{m.group(1)}{key} = {value}{m.group(2) or ''}"
            return "\n".join(lines) + "\n"
    lines.insert(start + 1, f"{key} = {value}")
    return "\n".join(lines) + "\n"


def toml_value(knob, v):
    return str(int(v)) if knob == "nc" else repr(float(v))


def read_series(path):
    try:
        with open(path, newline="") as f:
            rows = list(csv.DictReader(f))
    except OSError as e:
        raise ValueError(f"{path}: cannot read it ({e.strerror})")
    if not rows:
        raise ValueError(f"{path}: no rows")
    need = ("eps_z", "p_eff", "q_eff", "eps_v_cells")
    missing = [c for c in need if c not in rows[0]]
    if missing:
        raise ValueError(f"{path}: missing columns {', '.join(missing)}")
    try:
        return {c: [float(r[c]) for r in rows] for c in need}
    except (TypeError, ValueError):
        raise ValueError(f"{path}: a row that is not numbers")


def interp(x, xs, ys):
    """Linear interpolation in a non-decreasing xs (held at the ends)."""
    if x <= xs[0]:
        return ys[0]
    if x >= xs[-1]:
        return ys[-1]
    lo, hi = 0, len(xs) - 1
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if xs[mid] <= x:
            lo = mid
        else:
            hi = mid
    if xs[hi] == xs[lo]:
        return ys[hi]
    t = (x - xs[lo]) / (xs[hi] - xs[lo])
    return ys[lo] + t * (ys[hi] - ys[lo])


def monotone(series):
    """eps_z made non-decreasing (a running maximum), so that interpolation is defined."""
    out, m = [], -math.inf
    for v in series["eps_z"]:
        m = max(m, v)
        out.append(m)
    return out


def measures(series):
    ez = monotone(series)
    end = min(EPS_END, ez[-1])
    return {
        "eps_z_end": ez[-1],
        "peak_q": max(series["q_eff"]),
        "p_end": interp(end, ez, series["p_eff"]),
        "max_eps_v": max(abs(v) for v in series["eps_v_cells"]),
    }


def path_error(a, b, sigma_c):
    ea, eb = monotone(a), monotone(b)
    end = min(EPS_END, ea[-1], eb[-1])
    if end <= 0:
        return math.nan
    total = 0.0
    for k in range(GRID_POINTS):
        e = end * k / (GRID_POINTS - 1)
        dp = interp(e, ea, a["p_eff"]) - interp(e, eb, b["p_eff"])
        dq = interp(e, ea, a["q_eff"]) - interp(e, eb, b["q_eff"])
        total += math.hypot(dp, dq)
    return total / GRID_POINTS / sigma_c


def read_run_json(run_dir):
    path = os.path.join(run_dir, "run.json")
    try:
        with open(path) as f:
            return json.load(f)
    except OSError:
        return None
    except ValueError as e:
        raise ValueError(f"{path}: not JSON ({e})")


def dig(d, *keys):
    for k in keys:
        if not isinstance(d, dict) or k not in d:
            return None
        d = d[k]
    return d


def run_facts(info):
    """wall seconds, steps, grains and dt from a run.json (None where absent)."""
    wall = dig(info, "timing", "seconds")
    steps = dig(info, "outcome", "steps")
    grains = dig(info, "grains", "count")
    dt = dig(info, "run", "dt")
    return wall, steps, grains, dt


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter,
                                 epilog="see the module docstring for the metrics")
    ap.add_argument("--knob", required=True, choices=sorted(DEFAULT_VALUES))
    ap.add_argument("--sample", required=True, help="run directory of scenes/quick/loose.toml")
    ap.add_argument("-o", "--out", required=True, help="output directory")
    ap.add_argument("--quicksand", default="build/apps/quicksand", help="the quicksand binary")
    ap.add_argument("--scene", default=None, help="the scene the variants derive from "
                    "(default: scenes/quick/loose.toml beside this script)")
    ap.add_argument("--values", type=float, nargs="+", default=None)
    ap.add_argument("--rerun", action="store_true")
    ap.add_argument("--timeout", type=float, default=3600.0, help="seconds per variant")
    args = ap.parse_args()

    here = os.path.dirname(os.path.abspath(__file__))
    scene_path = os.path.normpath(args.scene or
                                  os.path.join(here, "..", "scenes", "quick", "loose.toml"))
    try:
        with open(scene_path) as f:
            scene_text = f.read()
    except OSError as e:
        fail(f"{scene_path}: cannot read the scene ({e.strerror})")
    try:
        import tomllib
        scene = tomllib.loads(scene_text)
    except ImportError:
        scene = None
    except ValueError as e:
        fail(f"{scene_path}: not TOML ({e})")

    binary = args.quicksand
    if os.sep not in binary:
        binary = shutil.which(binary) or binary
    if not (os.path.isfile(binary) and os.access(binary, os.X_OK)):
        fail(f"{args.quicksand}: no quicksand binary there (--quicksand BIN)")
    sample = os.path.abspath(args.sample)
    if not os.path.isdir(sample):
        fail(f"{args.sample}: no such sample run directory (make one with `quicksand run "
             f"scenes/quick/loose.toml -o {args.sample}`)")
    checkpoint = os.path.join(sample, "compression", "checkpoint.h5")
    if not os.path.isfile(checkpoint):
        checkpoint = os.path.join(sample, "checkpoint.h5")
        if not os.path.isfile(checkpoint):
            fail(f"{os.path.join(sample, 'compression', 'checkpoint.h5')}: missing: "
                 f"{args.sample} holds no compressed sample")

    sigma_c = 5e3
    section, key, default = KNOB_KEY[args.knob]
    scene_value = default
    if scene is not None:
        sigma_c = float(dig(scene, "compression", "stress") or sigma_c)
        v = dig(scene, section, key)
        scene_value = float(v) if v is not None else default
    values = sorted(set(args.values or DEFAULT_VALUES[args.knob]))
    if args.knob == "dt":
        reference = values[0]
    else:
        reference = scene_value
        if reference not in values:
            values = sorted(values + [reference])

    out = os.path.abspath(args.out)
    scenes_dir = os.path.join(out, args.knob, "scenes")
    runs_dir = os.path.join(out, args.knob, "runs")
    os.makedirs(scenes_dir, exist_ok=True)
    os.makedirs(runs_dir, exist_ok=True)

    rows, series = [], {}
    for v in values:
        name = f"{args.knob}_{fmt_value(args.knob, v)}"
        row = {"knob": args.knob, "value": v, "reference": int(v == reference), "message": ""}
        elapsed = None
        sample_shear = read_run_json(sample) if v == scene_value else None
        if sample_shear is not None and os.path.isfile(os.path.join(sample, "series.csv")):
            run_dir, code = sample, 0   # the sample's own shear is this variant
            row["message"] = "the sample's own shear"
        else:
            run_dir = os.path.join(runs_dir, name)
            variant = os.path.join(scenes_dir, name + ".toml")
            text = set_key(scene_text, section, key, toml_value(args.knob, v))
            with open(variant, "w") as f:
                f.write(f"# {name}: {scene_path} with only [{section}] {key} changed "
                        f"(bench/speed_accuracy.py)\n" + text)
            old = read_run_json(run_dir)
            if old is not None and not args.rerun and dig(old, "outcome") is not None:
                code = 0 if os.path.isfile(os.path.join(run_dir, "series.csv")) else 1
                row["message"] = "earlier run reused"
                if "blew" in json.dumps(dig(old, "outcome")).lower():
                    code = 3
            else:
                cmd = [binary, "run", variant, "-o", run_dir, "--from", sample, "--overwrite"]
                print("speed_accuracy: " + " ".join(cmd), flush=True)
                t0 = time.monotonic()
                elapsed = None
                try:
                    proc = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                          text=True, timeout=args.timeout)
                    code = proc.returncode
                    log = proc.stdout
                except subprocess.TimeoutExpired as e:
                    code, log = -1, (e.stdout or b"").decode() if isinstance(e.stdout, bytes) \
                        else (e.stdout or "")
                    row["message"] = f"timed out after {args.timeout:g} s"
                with open(os.path.join(out, args.knob, name + ".log"), "w") as f:
                    f.write(log)
                elapsed = time.monotonic() - t0
                print(f"speed_accuracy: {name}: exit {code} after {elapsed:.1f} s", flush=True)
                if code not in (0, 3, -1):
                    last = [ln for ln in log.splitlines() if ln.strip()][-1:] or [""]
                    row["message"] = last[0][:200]
        row["exit_code"] = code
        row["run_dir"] = run_dir
        row["status"] = {0: "ok", 3: "blew up", -1: "timed out"}.get(code, "failed")
        try:
            info = read_run_json(run_dir)
        except ValueError as e:
            info, row["message"] = None, str(e)
        wall, steps, grains, dt = run_facts(info or {})
        if wall is None and run_dir != sample and elapsed is not None:
            wall = elapsed   # no run.json (refused, timed out): the process's own wall time
            row["message"] = (row["message"] + " (wall_s: the process, no run.json)").strip()
        row.update(wall_s=wall, steps=steps, grains=grains, dt_s=dt)
        if steps is not None and grains is not None:
            row["grain_steps"] = int(steps) * int(grains)
        if row["status"] == "ok":
            try:
                series[v] = read_series(os.path.join(run_dir, "series.csv"))
            except ValueError as e:
                row["status"], row["message"] = "failed", str(e)
        rows.append(row)

    ref = series.get(reference)
    ref_m = measures(ref) if ref is not None else None
    for row in rows:
        s = series.get(row["value"])
        if s is None:
            continue
        m = measures(s)
        row.update(eps_z_end=m["eps_z_end"], peak_q_kPa=m["peak_q"] / 1e3,
                   p_end_kPa=m["p_end"] / 1e3, max_eps_v_cells=m["max_eps_v"])
        if ref_m is not None:
            row.update(path_error=path_error(s, ref, sigma_c),
                       peak_q_diff_kPa=(m["peak_q"] - ref_m["peak_q"]) / 1e3,
                       p_end_diff_kPa=(m["p_end"] - ref_m["p_end"]) / 1e3,
                       max_eps_v_cells_diff=m["max_eps_v"] - ref_m["max_eps_v"])
    if ref_m is None:
        print(f"speed_accuracy: the reference {args.knob} = {fmt_value(args.knob, reference)} "
              "did not finish: no errors", file=sys.stderr)

    csv_path = os.path.join(out, f"{args.knob}.csv")
    with open(csv_path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=FIELDS)
        w.writeheader()
        for row in rows:
            w.writerow({k: ("" if row.get(k) is None else
                            (f"{row[k]:.6g}" if isinstance(row[k], float) else row[k]))
                        for k in FIELDS})
    print(csv_path)
    chart(args.knob, rows, reference, os.path.join(out, f"{args.knob}.png"))

    finished = [r for r in rows if r["status"] == "ok"]
    if finished:
        plots = os.path.join(out, args.knob, "plots")
        cmd = [binary, "plot"] + [f"{r['run_dir']}={args.knob} {fmt_value(args.knob, r['value'])}"
                                  for r in finished] + ["-o", plots]
        proc = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        if proc.returncode != 0:
            print(f"speed_accuracy: quicksand plot failed (exit {proc.returncode}): "
                  f"{proc.stdout.strip()[-300:]}", file=sys.stderr)
        else:
            print(plots)
    return 0


def chart(knob, rows, reference, path):
    try:
        import matplotlib
    except ImportError:
        print(f"speed_accuracy: {path}: not drawn: {sys.executable} has no matplotlib "
              "(run it with /usr/bin/python3, which has python3-matplotlib)", file=sys.stderr)
        return
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    label = {"dt": "dt_safety", "kw": "Kw (Pa)", "nc": "Nc"}[knob]
    fig, ax = plt.subplots(figsize=(6.4, 4.8), dpi=120)
    ok = [r for r in rows if r.get("path_error") is not None and r.get("wall_s") is not None]
    bad = [r for r in rows if r["status"] != "ok" and r.get("wall_s") is not None]
    if not ok and not bad:
        print(f"speed_accuracy: {path}: not drawn: no variant has a cost", file=sys.stderr)
        return
    ax.plot([r["wall_s"] for r in ok], [r["path_error"] for r in ok], "o-", color="C0",
            label="finished")
    for k, r in enumerate(ok):
        ax.annotate(fmt_value(knob, r["value"]) + (" (ref)" if r["value"] == reference else ""),
                    (r["wall_s"], r["path_error"]), textcoords="offset points",
                    xytext=(5, 5 if k % 2 == 0 else -12), fontsize="small")
    top = max([r["path_error"] for r in ok] + [0.01]) * 1.15
    for r in bad:
        ax.plot([r["wall_s"]], [top], "x", color="C3", markersize=10)
        ax.annotate(f"{fmt_value(knob, r['value'])}: {r['status']}", (r["wall_s"], top),
                    textcoords="offset points", xytext=(5, -12), fontsize="small", color="C3")
    if bad:
        ax.plot([], [], "x", color="C3", label="failed (drawn at the top)")
    ax.axhline(0.01, color="grey", linestyle=":", label="1% of the confining stress")
    if any(r["wall_s"] > 0 for r in ok + bad):
        ax.set_xscale("log")
    if top > 0.2:   # errors over orders of magnitude: linear below 0.1%, logarithmic above
        ax.set_yscale("symlog", linthresh=1e-3)
        ax.set_ylim(bottom=0, top=top * 3)
    else:
        ax.set_ylim(bottom=0, top=top * 1.1)
    ax.set_xlabel("cost: wall seconds of the shear")
    what = "the finest dt_safety" if knob == "dt" else "the scene's value (sensitivity)"
    ax.set_ylabel("q-p' path distance / confining stress")
    ax.set_title(f"{label}: error against {what}")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize="small")
    fig.tight_layout()
    fig.savefig(path + ".partial.png")
    os.replace(path + ".partial.png", path)
    plt.close(fig)
    print(path)


if __name__ == "__main__":
    sys.exit(main())
