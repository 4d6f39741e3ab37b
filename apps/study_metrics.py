"""The study's measures of a run and its distance from the reference run (docs/speed-accuracy.md)."""
import csv
import json
import math
import os
import statistics

from liquefaction import liquefaction_strain

GRID_POINTS = 200
EPS_END = 0.01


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
        "eps_liq": liquefaction_strain(ez, series["p_eff"]),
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


def run_cost(run_dir, with_compression):
    """wall seconds, steps, grains and dt of a run directory (None where absent); with
    `with_compression` the compression stage's seconds and steps (run_dir/compression) are added."""
    info = read_run_json(run_dir) or {}
    wall, steps = dig(info, "timing", "seconds"), dig(info, "outcome", "steps")
    grains, dt = dig(info, "grains", "count"), dig(info, "run", "dt")
    if with_compression and wall is not None and steps is not None:
        first = read_run_json(os.path.join(run_dir, "compression")) or {}
        c_wall, c_steps = dig(first, "timing", "seconds"), dig(first, "outcome", "steps")
        if c_wall is None or c_steps is None:
            return None, None, grains, dt
        wall, steps = wall + c_wall, steps + c_steps
    return wall, steps, grains, dt


def cost_ratios(rows):
    """Each row's wall time over the reference's in the same turn, median over the turns: a
    change of load between turns cancels out (only with --repeats > 1)."""
    ref = next((r for r in rows if r["reference"]), None)
    if ref is None or len(ref.get("walls", [])) < 2:
        return
    for row in rows:
        if len(row.get("walls", [])) == len(ref["walls"]):
            row["cost_ratio"] = statistics.median(w / r for w, r in zip(row["walls"], ref["walls"]))


def compare(rows, sigma_c):
    """Fills every finished row's measures and its differences from the reference row's."""
    ref = next((r for r in rows if r["reference"] and r["series"] is not None), None)
    ref_m = measures(ref["series"]) if ref is not None else None
    for row in rows:
        if row["series"] is None:
            continue
        m = measures(row["series"])
        row.update(eps_z_end=m["eps_z_end"], peak_q_kPa=m["peak_q"] / 1e3,
                   p_end_kPa=m["p_end"] / 1e3, eps_liq=m["eps_liq"],
                   max_eps_v_cells=m["max_eps_v"])
        if ref_m is None:
            continue
        row.update(path_error=path_error(row["series"], ref["series"], sigma_c),
                   peak_q_diff_kPa=(m["peak_q"] - ref_m["peak_q"]) / 1e3,
                   p_end_diff_kPa=(m["p_end"] - ref_m["p_end"]) / 1e3,
                   max_eps_v_cells_diff=m["max_eps_v"] - ref_m["max_eps_v"])
        if m["eps_liq"] is not None and ref_m["eps_liq"] is not None:
            row["eps_liq_diff"] = m["eps_liq"] - ref_m["eps_liq"]
    return ref is not None


GAMMA_W = 9810.0   # N/m^3, the unit weight that turns K into the mobility K / gamma_w (the engine's)


def water_consolidation_rate(run_dir):
    """Knob k: c_w / H_dr^2 per unit conductivity (1/s per m/s) of a shear drained at both z
    walls, c_w = K Kw / (gamma_w n) the water's own consolidation coefficient (the skeleton's
    compressibility left out), n the compressed sample's porosity, H_dr half the height of its
    grain centres (the hull the water drains across); and the shear's strain rate (1/s). None
    where the run directories lack them."""
    info = read_run_json(run_dir) or {}
    kw, rate = dig(info, "pore_water", "kw"), dig(info, "triaxial", "strain_rate")
    sample = dig(info, "triaxial", "compressed_sample")
    if not kw or not rate or not sample:
        return None
    compression = os.path.dirname(sample)
    box = dig(read_run_json(compression) or {}, "final", "box")
    try:
        with open(os.path.join(compression, "grains.csv"), newline="") as f:
            grains = [(float(r["z"]), float(r["radius"])) for r in csv.DictReader(f)]
    except (OSError, KeyError, ValueError):
        return None
    if not box or not grains:
        return None
    solid = sum(4.0 / 3.0 * math.pi * r ** 3 for _, r in grains)
    porosity = 1.0 - solid / (box[0] * box[1] * box[2])
    half = 0.5 * (max(z for z, _ in grains) - min(z for z, _ in grains))
    return kw / (GAMMA_W * porosity * half * half), rate
