#!/usr/bin/env python3
"""The cost per grain-step from 14000 grains up, on packings the project makes itself: the
14000-grain 5 kPa packing (bench/peers/packing5k_14000.txt) and its mirror tilings (bench/
mirror_packing.py) 2x2x1 (56000 grains) and 2x2x4 (224000), each run by quicksand_bench_run dry and
with pore water (Kw = 10 MPa, Nc = 33, dt 2e-8 s), round-robin, one thread. Prints per size the median
grain-steps per second, its ratio to 14000 grains', the engine's bytes per grain (grains and
contacts) and the process's peak resident memory per grain (the pore mesh included when wet).

  bench/large_samples.py [--bench build/bench/quicksand_bench_run] [--steps 300] [--runs 3]
                         [--tiles 2x2x1,2x2x4] [--wet-steps 100] [--out FILE.json]
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SOURCE = os.path.join(REPO, "bench", "peers", "packing5k_14000.txt")
# The wet runs' step is below every size's limit (the pore bound falls with N: 5.8e-8 s at 56000
# grains), so that all sizes step alike.
WET = ["--pore-water", "1e7", "--cells-per-part", "33", "--dt", "2e-8"]


def command(bench, packing, steps, wet):
    return [bench, "--packing", packing, "--steps", str(steps), "--threads", "1"] + (WET if wet else [])


def run_once(bench, packing, steps, wet):
    cmd = command(bench, packing, steps, wet)
    proc = subprocess.run(cmd, capture_output=True, text=True)
    if proc.returncode != 0:
        sys.exit(f"large_samples: {' '.join(cmd)} exited {proc.returncode}:\n{proc.stderr}")
    lines = [l for l in proc.stdout.splitlines() if l.startswith("RESULT ")]
    if not lines:
        sys.exit(f"large_samples: {' '.join(cmd)} printed no RESULT line")
    return json.loads(lines[-1][len("RESULT "):])


def peak_rss_kb(bench, packing, steps, wet):
    """The peak resident set of one run, from GNU time's format (kB)."""
    cmd = ["/usr/bin/time", "-f", "%M"] + command(bench, packing, steps, wet)
    proc = subprocess.run(cmd, capture_output=True, text=True)
    if proc.returncode != 0:
        sys.exit(f"large_samples: {' '.join(cmd)} exited {proc.returncode}:\n{proc.stderr}")
    return int(proc.stderr.strip().splitlines()[-1])


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bench", default=os.path.join(REPO, "build", "bench", "quicksand_bench_run"))
    ap.add_argument("--steps", type=int, default=300)
    ap.add_argument("--wet-steps", type=int, default=100)
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--tiles", default="2x2x1,2x2x4")
    ap.add_argument("--out")
    args = ap.parse_args()
    if not os.access(args.bench, os.X_OK):
        sys.exit(f"large_samples: {args.bench}: not an executable (build quicksand_bench_run)")
    if not os.path.exists("/usr/bin/time"):
        sys.exit("large_samples: /usr/bin/time is missing (Debian: apt-get install time)")
    work = tempfile.mkdtemp(prefix="quicksand-large-")
    packings = {14000: SOURCE}
    for tiles in args.tiles.split(","):
        try:
            nx, ny, nz = (int(v) for v in tiles.split("x"))
        except ValueError:
            sys.exit(f"large_samples: --tiles {tiles}: expected NXxNYxNZ, e.g. 2x2x1")
        path = os.path.join(work, f"packing_{tiles}.txt")
        subprocess.run([sys.executable, os.path.join(REPO, "bench", "mirror_packing.py"), SOURCE, path,
                        str(nx), str(ny), str(nz)], check=True, stdout=subprocess.DEVNULL)
        packings[14000 * nx * ny * nz] = path
    report = {}
    for wet in (False, True):
        steps = args.wet_steps if wet else args.steps
        rates = {n: [] for n in packings}
        last = {}
        for _ in range(args.runs):
            for n, path in packings.items():
                result = run_once(args.bench, path, steps, wet)
                rates[n].append(result["grain_steps_per_s"])
                last[n] = result
        base = statistics.median(rates[14000])
        for n, path in packings.items():
            rss = peak_rss_kb(args.bench, path, 10, wet)
            median = statistics.median(rates[n])
            row = {"grains": n, "wet": wet, "median_grain_steps_per_s": median, "runs": rates[n],
                   "cost_per_grain_step_over_14000": base / median,
                   "engine_bytes_per_grain": last[n]["engine_bytes_per_grain"],
                   "peak_rss_bytes_per_grain": rss * 1024.0 / n,
                   "contacts_per_grain": last[n]["contacts_per_grain"]}
            report[f"{'wet' if wet else 'dry'}_{n}"] = row
            print(f"{'wet' if wet else 'dry'} N = {n}: {median / 1e6:.2f} M grain-steps/s (median of "
                  f"{args.runs}), cost per grain-step {base / median:.3f} x 14000's; engine "
                  f"{row['engine_bytes_per_grain']:.0f} B/grain, process peak {row['peak_rss_bytes_per_grain']:.0f} "
                  f"B/grain; {row['contacts_per_grain']:.2f} contacts/grain", flush=True)
    if args.out:
        with open(args.out, "w") as f:
            json.dump(report, f, indent=2)


if __name__ == "__main__":
    main()
