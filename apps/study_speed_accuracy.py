"""Speed against accuracy of the undrained triaxial shear, one knob at a time (issue 6).

Runs variants of a triaxial scene that change only one knob, and charts the cost of each (wall
seconds, grain-steps) against its error. Run by `quicksand study speed-accuracy` (which embeds this
file and passes --quicksand itself). docs/speed-accuracy.md states the metrics and the findings.

usage:
  quicksand study speed-accuracy --knob dt|kw|nc|skin|volume --sample RUN_DIR -o OUT_DIR
                                 [--scene SCENE] [--values V ...] [--rerun] [--timeout S]
                                 [--repeats K]
  quicksand study speed-accuracy --knob n -o OUT_DIR [--reference RUN_DIR] [--seeds S ...]
                                 [--scene SCENE] [--values N ...] [--rerun] [--timeout S]
                                 [--repeats K]

  --scene SCENE     the triaxial scene the variants derive from (default scenes/quick/loose.toml)
  --sample RUN_DIR  a run of SCENE (`quicksand run SCENE -o RUN_DIR`): every variant shears its
                    compressed sample (`quicksand run VARIANT.toml -o ... --from RUN_DIR`), and its
                    own shear is the variant equal to the scene instead of running that one again
  --knob dt         [run] dt_safety = 0.05 0.1 0.3 0.6 1.0 2.0; reference: the smallest. Above 1
                    the variant sets [run] stability_study = true, so that it runs (and may blow up)
  --knob kw         [pore_water] kw = 0 1e6 1e7 1e8 Pa; reference: the scene's (sensitivity)
  --knob nc         [pore_water] cells_per_part = 3 10 33 100; reference: the scene's (sensitivity)
  --knob skin       [run] skin = 0.02 0.05 0.1 0.3 1 x R_min (the smaller radius of [grains]
                    radius); reference: the scene's (default 0.1 R_min). Cost only: the result
                    should not move
  --knob volume     [shear] lateral = "servo" with the scene's [pore_water] (0, the reference) or
                    "constant_volume" without water (1): the undrained shortcut against the pore
                    constraint (docs/speed-accuracy.md, "Constant volume")
  --knob k          [pore_water] hydraulic_conductivity = 0 1e-5 1e-4 1e-3 1e-2 1e-1 m/s with
                    drained = ["z_min", "z_max"] (every variant, the reference K = 0 too, on the
                    hull-only mesh: boundary_layer = false, which drained walls need): from
                    undrained to drained parts (docs/results.md, "Partial drainage"); also writes
                    OUT_DIR/k_drainage.png, the liquefaction strain and the final p' against K
  --knob n          [grains] count = 500 1000 2000 4000 8000, each seed of --seeds (default 1;
                    the top-level `seed`), each compressed and sheared afresh (no --sample); cost:
                    compression + shear. Reference: --reference RUN_DIR, a finished run of the
                    same scene at the largest N (e.g. scenes/paper/loose.toml at 14000), or else
                    the largest N of --values with the first seed
  --values V ...    other values of the knob (the scene's own value is added for kw, nc, skin)
  --rerun           run variants again whose run directory already holds a finished run.json
  --timeout S       seconds per variant (default 3600)
  --repeats K       run every variant K times, in turns, and take the median wall time as its
                    cost (the runs are deterministic: only the time differs), and cost_ratio: the
                    median over the turns of its wall time over the reference's in that turn;
                    with K > 1 the scene's own value is run too rather than taken from the
                    sample's shear

Writes OUT_DIR/<knob>.csv (a row per variant), OUT_DIR/<knob>.png (the q-p' path distance
against wall seconds and against grain-steps, log scales; failed variants drawn as crosses at the
top), the variant scenes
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
  eps_liq      the first eps_z at which p' < 10% of its maximum so far (the quick tests'
               liquefaction threshold; empty if never), and its difference from R's
  max_eps_v    max |eps_v_cells| over the rows (the pore cells' volumetric strain), and R's minus it

Exit codes: 0 done (failed variants are rows with status "blew up" / "failed" / "timed out", not
an error), 2 bad input (the message names the file).
"""
import argparse
import csv
import os
import shutil
import statistics
import subprocess
import sys
import time

from study_chart import LABEL, chart, drainage_chart, point_label
from study_metrics import (compare, cost_ratios, dig, read_run_json, read_series, run_cost,
                           water_consolidation_rate)
from study_scene import KNOB_KEY, fail, fmt_value, read_scene, with_keys

DEFAULT_VALUES = {
    "dt": [0.05, 0.1, 0.3, 0.6, 1.0, 2.0],
    "kw": [0.0, 1e6, 1e7, 1e8],
    "nc": [3, 10, 33, 100],
    "skin": [0.02, 0.05, 0.1, 0.3, 1.0],
    "n": [500, 1000, 2000, 4000, 8000],
    "volume": [0, 1],
    "k": [0.0, 1e-5, 1e-4, 1e-3, 1e-2, 1e-1],
}
# `quicksand run`'s exit code for a run.json outcome status (docs/commands.md, the exit codes).
EXIT_CODE = {"blew_up": 3, "not_at_rest": 4, "output_failed": 5, "error": 1, "interrupted": 130}

FIELDS = ["knob", "value", "seed", "reference", "status", "exit_code", "wall_s", "wall_s_runs",
          "cost_ratio", "steps", "grains",
          "grain_steps", "dt_s", "eps_z_end", "path_error", "peak_q_kPa", "peak_q_diff_kPa",
          "p_end_kPa", "p_end_diff_kPa", "eps_liq", "eps_liq_diff", "max_eps_v_cells",
          "max_eps_v_cells_diff", "run_dir", "message"]


class Study:
    """The variants of one knob: their scenes, runs, costs and errors."""

    def __init__(self, args, scene_path, scene_text, scene):
        self.args, self.knob = args, args.knob
        self.scene_path, self.scene_text = scene_path, scene_text
        self.sigma_c = float(dig(scene, "compression", "stress") or 5e3)
        self.r_min = float((dig(scene, "grains", "radius") or [0.45e-3])[0])
        section, key, default = KNOB_KEY[self.knob]
        v = dig(scene, section, key)
        if self.knob == "skin":
            self.scene_value = float(v) / self.r_min if v else default
        elif self.knob == "n":
            self.scene_value = float(v) if v is not None else None
        elif self.knob == "volume":
            self.scene_value = float(v == "constant_volume")
        else:
            self.scene_value = float(v) if v is not None else default
        self.out = os.path.abspath(args.out)
        self.scenes_dir = os.path.join(self.out, self.knob, "scenes")
        self.runs_dir = os.path.join(self.out, self.knob, "runs")
        os.makedirs(self.scenes_dir, exist_ok=True)
        os.makedirs(self.runs_dir, exist_ok=True)

    def variant_text(self, value, seed):
        section, key, _ = KNOB_KEY[self.knob]
        if self.knob == "skin":
            edits = [(section, key, value * self.r_min)]
        elif self.knob == "volume":   # the shortcut has no water; the constraint needs [pore_water]
            edits = ([("pore_water", None, None), (section, key, "constant_volume")] if value
                     else [(section, key, "servo")])
        elif self.knob in ("nc", "n"):
            edits = [(section, key, int(value))]
        elif self.knob == "k":   # drained walls need the hull-only mesh; the reference has it too
            edits = [(section, "boundary_layer", False), (section, key, float(value))]
            if value > 0:
                edits.append((section, "drained", ["z_min", "z_max"]))
        else:
            edits = [(section, key, float(value))]
        if self.knob == "dt" and value > 1.0:
            edits.append(("run", "stability_study", True))
        if seed is not None:
            edits.append((None, "seed", seed))
        return with_keys(self.scene_text, edits)

    def run_variant(self, row, name, text, sample, again=False):
        """Writes the variant scene and runs it (or, unless `again` or --rerun, reuses a finished
        earlier run); returns the exit code and the wall seconds of the process (None if not run
        now)."""
        run_dir = row["run_dir"]
        variant = os.path.join(self.scenes_dir, name + ".toml")
        with open(variant, "w") as f:
            f.write(f"# {name}: {self.scene_path} with only {LABEL[self.knob]} changed "
                    f"(quicksand study speed-accuracy)\n" + text)
        old = read_run_json(run_dir)
        if old is not None and not (again or self.args.rerun) and dig(old, "outcome") is not None:
            row["message"] = "earlier run reused"
            code = EXIT_CODE.get(dig(old, "outcome", "status"), 0)   # as `quicksand run` exited
            return (code if os.path.isfile(os.path.join(run_dir, "series.csv")) else 1), None
        cmd = [self.args.quicksand, "run", variant, "-o", run_dir, "--overwrite"]
        if sample is not None:
            cmd += ["--from", sample]
        print("quicksand study: " + " ".join(cmd), flush=True)
        t0 = time.monotonic()
        try:
            proc = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                  text=True, timeout=self.args.timeout)
            code, log = proc.returncode, proc.stdout
        except subprocess.TimeoutExpired as e:
            out = e.stdout or ""
            code, log = -1, out.decode() if isinstance(out, bytes) else out
            row["message"] = f"timed out after {self.args.timeout:g} s"
        elapsed = time.monotonic() - t0
        with open(os.path.join(self.out, self.knob, name + ".log"), "w") as f:
            f.write(log)
        print(f"quicksand study: {name}: exit {code} after {elapsed:.1f} s", flush=True)
        if code not in (0, 3, -1):
            last = [ln for ln in log.splitlines() if ln.strip()][-1:] or [""]
            row["message"] = last[0][:200]
        return code, elapsed

    def variant(self, value, seed, sample, reference):
        name = f"{self.knob}_{fmt_value(self.knob, value)}"
        if seed is not None:
            name += f"_seed{seed}"
        row = {"knob": self.knob, "value": value, "seed": seed, "reference": int(reference),
               "message": "", "run_dir": os.path.join(self.runs_dir, name)}
        elapsed = None
        own = (sample is not None and value == self.scene_value and self.args.repeats == 1 and
               self.knob != "k" and   # the reference K = 0 is on the hull-only mesh, unlike the scene
               read_run_json(sample) is not None and
               os.path.isfile(os.path.join(sample, "series.csv")))
        if own:
            row["run_dir"], code = sample, 0   # the sample's own shear is this variant
            row["message"] = "the sample's own shear"
        else:
            code, elapsed = self.run_variant(row, name, self.variant_text(value, seed), sample)
        row.update(name=name, sample=sample)
        return self.finish(row, code, elapsed, with_compression=sample is None)

    def repeat(self, row):
        """Runs a variant once more (the same result: runs are deterministic) for its cost; the
        row's wall_s becomes the median of its runs."""
        if "name" not in row or row["status"] != "ok":
            return
        text = self.variant_text(row["value"], row["seed"])
        self.run_variant(row, row["name"], text, row["sample"], True)
        wall, _, _, _ = run_cost(row["run_dir"], row["sample"] is None)
        if wall is not None:
            row["walls"].append(wall)
            row["wall_s"] = statistics.median(row["walls"])
            row["wall_s_runs"] = " ".join(f"{w:.3f}" for w in row["walls"])

    def external(self, run_dir, value, seed):
        """A finished run given on the command line (--reference) as the reference variant."""
        row = {"knob": self.knob, "value": value, "seed": seed, "reference": 1, "run_dir": run_dir,
               "message": "--reference"}
        return self.finish(row, 0, None, with_compression=True)

    def finish(self, row, code, elapsed, with_compression):
        row["exit_code"] = code
        row["status"] = {0: "ok", 3: "blew up", -1: "timed out"}.get(code, "failed")
        try:
            wall, steps, grains, dt = run_cost(row["run_dir"], with_compression)
        except ValueError as e:
            wall, steps, grains, dt = None, None, None, None
            row["message"] = str(e)
        if wall is None and elapsed is not None:
            wall = elapsed   # no run.json (refused, timed out): the process's own wall time
            row["message"] = (row["message"] + " (wall_s: the process, no run.json)").strip()
        row.update(wall_s=wall, steps=steps, grains=grains, dt_s=dt, walls=[] if wall is None else [wall])
        if steps is not None and grains is not None:
            row["grain_steps"] = int(steps) * int(grains)
        row["series"] = None
        if row["status"] == "ok":
            try:
                row["series"] = read_series(os.path.join(row["run_dir"], "series.csv"))
            except ValueError as e:
                row["status"], row["message"] = "failed", str(e)
        return row


def write_csv(path, rows):
    with open(path + ".partial", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=FIELDS, extrasaction="ignore")
        w.writeheader()
        for row in rows:
            w.writerow({k: ("" if row.get(k) is None else
                            (f"{row[k]:.6g}" if isinstance(row[k], float) else row[k]))
                        for k in FIELDS})
    os.replace(path + ".partial", path)
    print(path)


def sample_run(path):
    sample = os.path.abspath(path)
    if not os.path.isdir(sample):
        fail(f"{path}: no such sample run directory (make one with `quicksand run SCENE -o {path}`)")
    if not any(os.path.isfile(os.path.join(sample, *p, "checkpoint.h5"))
               for p in (("compression",), ())):
        fail(f"{os.path.join(path, 'compression', 'checkpoint.h5')}: missing: {path} holds no "
             "compressed sample")
    return sample


def main():
    ap = argparse.ArgumentParser(prog="quicksand study speed-accuracy",
                                 description=__doc__.split("\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter,
                                 epilog="see docs/speed-accuracy.md for the metrics")
    ap.add_argument("--knob", required=True, choices=sorted(DEFAULT_VALUES))
    ap.add_argument("--sample", help="run directory of SCENE (every knob but n)")
    ap.add_argument("--reference", help="knob n: a finished run of SCENE at the largest N")
    ap.add_argument("--seeds", type=int, nargs="+", default=None, help="knob n: the seeds")
    ap.add_argument("-o", "--out", required=True, help="output directory")
    ap.add_argument("--quicksand", default="quicksand", help="the quicksand binary")
    ap.add_argument("--scene", default=os.path.join("scenes", "quick", "loose.toml"))
    ap.add_argument("--values", type=float, nargs="+", default=None)
    ap.add_argument("--rerun", action="store_true")
    ap.add_argument("--timeout", type=float, default=3600.0, help="seconds per variant")
    ap.add_argument("--repeats", type=int, default=1,
                    help="run every variant this many times in turns; the cost is the median")
    args = ap.parse_args()

    if os.sep not in args.quicksand:
        args.quicksand = shutil.which(args.quicksand) or args.quicksand
    if not (os.path.isfile(args.quicksand) and os.access(args.quicksand, os.X_OK)):
        fail(f"{args.quicksand}: no quicksand binary there (--quicksand BIN)")
    if args.knob == "n":
        if args.sample:
            fail("--sample: knob n compresses a sample per N and seed; give --reference instead")
        sample = None
    elif not args.sample:
        fail(f"--sample: knob {args.knob} shears one compressed sample: give its run directory")
    else:
        sample = sample_run(args.sample)
    if args.repeats < 1:
        fail(f"--repeats {args.repeats}: expected at least 1")
    if args.seeds and args.knob != "n":
        fail("--seeds: only knob n compresses new samples")
    scene_path = os.path.normpath(args.scene)
    scene_text, scene = read_scene(scene_path)
    study = Study(args, scene_path, scene_text, scene)

    values = sorted(set(args.values or DEFAULT_VALUES[args.knob]))
    rows = []
    if args.knob == "n":
        seeds = args.seeds or [1]
        ref_value = None
        if args.reference:
            ref_dir = os.path.abspath(args.reference)
            info = read_run_json(ref_dir)
            ref_value = dig(info, "grains", "count")
            if ref_value is None or not os.path.isfile(os.path.join(ref_dir, "series.csv")):
                fail(f"{os.path.join(args.reference, 'run.json')}: expected a finished run of "
                     f"{scene_path} (grains.count and series.csv)")
            rows.append(study.external(ref_dir, float(ref_value), dig(info, "seed")))
        for v in values:
            for k, seed in enumerate(seeds):
                ref = ref_value is None and v == values[-1] and k == 0
                rows.append(study.variant(v, seed, None, ref))
    else:
        reference = values[0] if args.knob == "dt" else study.scene_value
        if reference not in values:
            values = sorted(values + [reference])
        rows = [study.variant(v, None, sample, v == reference) for v in values]
    for _ in range(args.repeats - 1):   # in turns, so that a change of load hits every variant
        for row in rows:
            study.repeat(row)
    cost_ratios(rows)

    if not compare(rows, study.sigma_c):
        print("quicksand study: the reference variant did not finish: no errors", file=sys.stderr)
    write_csv(os.path.join(study.out, f"{args.knob}.csv"), rows)
    chart(args.knob, rows, os.path.join(study.out, f"{args.knob}.png"))
    if args.knob == "k":
        drained = next((r for r in rows if r["value"] > 0 and r["status"] == "ok"), None)
        consolidation = water_consolidation_rate(drained["run_dir"]) if drained else None
        drainage_chart(rows, os.path.join(study.out, "k_drainage.png"), consolidation)

    finished = [r for r in rows if r["status"] == "ok"]
    if finished:
        plots = os.path.join(study.out, args.knob, "plots")
        cmd = [args.quicksand, "plot"] + [f"{r['run_dir']}={point_label(args.knob, r)}"
                                          for r in finished] + ["-o", plots]
        proc = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        if proc.returncode != 0:
            print(f"quicksand study: quicksand plot failed (exit {proc.returncode}): "
                  f"{proc.stdout.strip()[-300:]}", file=sys.stderr)
        else:
            print(plots)
    return 0


if __name__ == "__main__":
    sys.exit(main())
