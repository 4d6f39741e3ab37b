"""`quicksand study speed-accuracy` end to end on a 300-grain sample (tests/data/tiny_triaxial.toml).

usage: study_test.py QUICKSAND DATA_DIR CASE    (CASE: dt | skin | n | kw | nc | volume | k | bad_input)

- dt: dt_safety 0.3 (the reference) runs, 10 (far above the real limit, stability_study set by
  the study; 3 ran through the affine sample's 0.2% shear unharmed) blows up: its row says
  "blew up" with exit code 3 and the study still exits 0.
- skin: the neighbour-list skin changes the cost only: every skin from 0.02 to 1 R_min gives a
  series.csv identical byte for byte to the default's (path distance exactly 0).
- n: knob n compresses a sample per N and seed (150 and 300 grains here); the largest N is the
  reference (distance 0), the other has a distance > 0 and the cost adds the compression's.
The dt case also checks the chart and `quicksand plot`'s q_p.png and summary.csv of the variants.
- kw: the water's stiffness takes effect, against what the effective stress principle bounds: Kw = 0
  leaves u_b = 0 on every row and p' within 2% of p (drained); for Kw > 0 the cells' compaction
  stays below 1.5 max(p) / Kw (the water cannot carry more than the total stress, u = -Kw eps_v)
  and falls as Kw grows (1e7 -> 1e8: below a fifth).
- nc: the partition follows the knob (the parts' mean cells within 5% of Nc)
  and the path moves with it (distance > 0 for Nc = 10 and 100, 0 for the scene's 33).
- volume: the constant-volume variant has no pore water (no pore_water in its run.json, u_b = 0 on
  every row) and keeps the box's volume (|eps_v| < 1e-12 on every row), its path lies off the pore
  constraint's (distance > 0) and the reference's is 0.
- k: every variant on the hull-only mesh (boundary_layer false in run.json, the reference K = 0
  too, not the sample's own shear), the drained ones through the z walls; the water balance of
  series.csv (water + drained constant to 1e-12) on every variant, nothing drained at K = 0, water
  out under the large K (the sample contracts), whose pore pressure stays below a tenth of the
  undrained variant's largest (measured 0.04%), and the drainage chart drawn.
- bad_input: a missing sample, --sample with knob n and an unknown study exit 2 naming what is wrong.
Each case works in its own temporary directory, so CTest may run them in parallel.
"""
import csv
import json
import os
import shutil
import subprocess
import sys
import tempfile


def run(cmd, expect):
    proc = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    if proc.returncode != expect:
        sys.exit(f"FAIL: {' '.join(cmd)}: exit {proc.returncode}, expected {expect}\n{proc.stdout}")
    return proc.stdout


def rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def check(condition, message):
    if not condition:
        sys.exit(f"FAIL: {message}")


def main():
    quicksand, data, case = sys.argv[1:4]
    scene = os.path.join(data, "tiny_triaxial.toml")
    work = tempfile.mkdtemp(prefix=f"quicksand-study-{case}-")
    sample = os.path.join(work, "sample")
    study = [quicksand, "-j", "1", "study", "speed-accuracy", "--scene", scene, "-o",
             os.path.join(work, "out")]
    if case in ("dt", "skin", "kw", "nc", "volume", "k"):
        run([quicksand, "-j", "1", "run", scene, "-o", sample], 0)
    if case == "dt":
        run(study + ["--knob", "dt", "--sample", sample, "--values", "0.3", "10"], 0)
        r = {row["value"]: row for row in rows(os.path.join(work, "out", "dt.csv"))}
        check(r["0.3"]["status"] == "ok" and r["0.3"]["reference"] == "1", f"dt 0.3: {r['0.3']}")
        check(r["10"]["status"] == "blew up" and r["10"]["exit_code"] == "3", f"dt 10: {r['10']}")
        for png in ("dt.png", os.path.join("dt", "plots", "q_p.png")):   # chart, quicksand plot
            check(os.path.isfile(os.path.join(work, "out", png)), f"{png} missing")
        summary = rows(os.path.join(work, "out", "dt", "plots", "summary.csv"))
        check([r["run"] for r in summary] == ["dt_safety 0.3 (ref)"], f"summary rows {summary}")
        check(float(summary[0]["eps_z_end"]) >= 0.2 and float(summary[0]["cn0"]) > 0,
              f"summary of the 0.3 run: {summary[0]}")
    elif case == "skin":
        run(study + ["--knob", "skin", "--sample", sample, "--values", "0.02", "0.3", "1"], 0)
        r = rows(os.path.join(work, "out", "skin.csv"))
        check(len(r) == 4, f"4 rows expected (3 skins + the default 0.1), got {len(r)}")
        with open(os.path.join(sample, "series.csv"), "rb") as f:
            reference = f.read()
        for row in r:
            check(row["status"] == "ok" and float(row["path_error"]) == 0.0, f"skin row {row}")
            with open(os.path.join(row["run_dir"], "series.csv"), "rb") as f:
                check(f.read() == reference, f"skin {row['value']}: series.csv differs")
    elif case == "n":
        run(study + ["--knob", "n", "--values", "150", "300"], 0)
        r = {row["value"]: row for row in rows(os.path.join(work, "out", "n.csv"))}
        check(r["300"]["reference"] == "1" and float(r["300"]["path_error"]) == 0.0, f"{r['300']}")
        check(r["150"]["status"] == "ok" and float(r["150"]["path_error"]) > 0.0, f"{r['150']}")
        check(int(r["150"]["grains"]) == 150, f"grains of N = 150: {r['150']['grains']}")
        shear = float(dig_seconds(os.path.join(r["300"]["run_dir"], "run.json")))
        check(float(r["300"]["wall_s"]) > shear, "knob n's cost must add the compression's")
    elif case == "kw":
        run(study + ["--knob", "kw", "--sample", sample, "--values", "0", "1e8"], 0)
        r = {float(row["value"]): row for row in rows(os.path.join(work, "out", "kw.csv"))}
        check(sorted(r) == [0.0, 1e7, 1e8] and all(x["status"] == "ok" for x in r.values()), f"{r}")
        for kw, row in r.items():
            series = rows(os.path.join(row["run_dir"], "series.csv"))
            p_max = max(float(x["p"]) for x in series)
            eps = max(abs(float(x["eps_v_cells"])) for x in series)
            if kw == 0.0:
                check(all(float(x["u_b"]) == 0.0 for x in series), "Kw = 0: u_b must stay 0")
                check(all(abs(float(x["p_eff"]) - float(x["p"])) < 0.02 * float(x["p"]) for x in series),
                      "Kw = 0: p' must follow the walls' p (drained)")
            else:
                check(eps < 1.5 * p_max / kw, f"Kw = {kw}: the cells' compaction {eps} exceeds 1.5 p / Kw")
        check(float(r[1e8]["max_eps_v_cells"]) < 0.2 * float(r[1e7]["max_eps_v_cells"]),
              f"Kw 1e7 -> 1e8 must cut the compaction: {r[1e7]['max_eps_v_cells']}, {r[1e8]['max_eps_v_cells']}")
    elif case == "nc":
        run(study + ["--knob", "nc", "--sample", sample, "--values", "10", "100"], 0)
        r = {float(row["value"]): row for row in rows(os.path.join(work, "out", "nc.csv"))}
        check(sorted(r) == [10.0, 33.0, 100.0] and all(x["status"] == "ok" for x in r.values()), f"{r}")
        for nc, row in r.items():
            with open(os.path.join(row["run_dir"], "run.json")) as f:
                water = json.load(f)["pore_water"]
            check(abs(water["cells_per_part_mean"] - nc) < 0.05 * nc, f"Nc = {nc}: {water}")
            check((float(row["path_error"]) == 0.0) == (nc == 33.0), f"Nc = {nc}: path distance {row['path_error']}")
    elif case == "k":
        run(study + ["--knob", "k", "--sample", sample, "--values", "1e-1"], 0)
        r = {float(row["value"]): row for row in rows(os.path.join(work, "out", "k.csv"))}
        check(sorted(r) == [0.0, 0.1] and all(x["status"] == "ok" for x in r.values()), f"{r}")
        check(r[0.0]["run_dir"] != sample and float(r[0.0]["path_error"]) == 0.0, f"reference {r[0.0]}")
        u_max = {}
        for k, row in r.items():
            with open(os.path.join(row["run_dir"], "run.json")) as f:
                water = json.load(f)["pore_water"]
            check(water["boundary_layer"] is False and water["hydraulic_conductivity"] == k and
                  water["drained"] == (["z_min", "z_max"] if k else []), f"K = {k}: {water}")
            series = rows(os.path.join(row["run_dir"], "series.csv"))
            start = float(series[0]["water"]) + float(series[0]["drained"])
            check(all(abs(float(x["water"]) + float(x["drained"]) - start) < 1e-12 * start for x in series),
                  f"K = {k}: water + drained must stay {start}")
            out = float(series[-1]["drained"])
            check(out == 0.0 if k == 0 else out > 0.0, f"K = {k}: drained {out}")
            u_max[k] = max(float(x["u_b"]) for x in series)
        check(u_max[0.1] < 0.1 * u_max[0.0], f"K = 0.1 must drain the pressure: u_b {u_max}")
        print(f"largest u_b: {u_max}")
        check(os.path.getsize(os.path.join(work, "out", "k_drainage.png")) > 10000, "k_drainage.png not drawn")
    elif case == "volume":
        run(study + ["--knob", "volume", "--sample", sample], 0)
        r = {float(row["value"]): row for row in rows(os.path.join(work, "out", "volume.csv"))}
        check(sorted(r) == [0.0, 1.0] and all(x["status"] == "ok" for x in r.values()), f"{r}")
        check(float(r[0.0]["path_error"]) == 0.0 and float(r[1.0]["path_error"]) > 0.0,
              f"path distances {r[0.0]['path_error']}, {r[1.0]['path_error']}")
        with open(os.path.join(r[1.0]["run_dir"], "run.json")) as f:
            info = json.load(f)
        check("pore_water" not in info and info["triaxial"]["lateral"] == "constant_volume",
              f"the constant-volume variant: {info.get('pore_water')}, {info['triaxial']}")
        series = rows(os.path.join(r[1.0]["run_dir"], "series.csv"))
        check(all(float(x["u_b"]) == 0.0 and abs(float(x["eps_v"])) < 1e-12 for x in series),
              "constant volume: u_b must stay 0 and the box keep its volume")
    elif case == "bad_input":
        missing = os.path.join(work, "no-such-run")
        out = run(study + ["--knob", "dt", "--sample", missing], 2)
        check(missing in out and "no such sample run directory" in out, out)
        out = run(study + ["--knob", "n", "--sample", missing], 2)
        check("--sample" in out and "--reference" in out, out)
        out = run([quicksand, "study", "speed-accuracy", "--knob", "dt", "--sample", work,
                   "--scene", os.path.join(work, "none.toml"), "-o", work], 2)
        check("compression" in out and "checkpoint.h5" in out, out)
        out = run([quicksand, "study", "no-such-study"], 2)
        check("unknown study 'no-such-study'" in out, out)
    else:
        sys.exit(f"unknown case {case}")
    shutil.rmtree(work)   # kept on failure, for a look
    print(f"study {case}: passed")


def dig_seconds(path):
    with open(path) as f:
        return json.load(f)["timing"]["seconds"]


if __name__ == "__main__":
    main()
