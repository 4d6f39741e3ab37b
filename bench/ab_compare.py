#!/usr/bin/env python3
"""Time two builds of quicksand_bench_run side by side: a change against its baseline.

Both binaries run the peers' benchmark scene (bench/quicksand_bench_run.cpp) on the same packings,
interleaved round by round (the order alternates from round to round), so machine noise hits both
alike. Prints, per packing, the median seconds of the timed steps of each and their ratio
(change / baseline: above 1 the change is slower), and the ratio of the fastest runs: a machine
whose speed switches between two levels (seen here: 25% apart, minutes at a time) can put the two
medians on different levels, while the fastest runs of each are the same level.

  bench/ab_compare.py BASELINE_BIN CHANGE_BIN [--N 2000,14000] [--steps 2000] [--runs 5]
                      [--threads 1] [--pore-water KW] [--out FILE.json]
                      [--baseline-env NAME=VALUE] [--change-env NAME=VALUE]
                      [--baseline-arg=OPTION] [--change-arg=OPTION]

The -env options set a variable for one side only: one binary at two kernel levels is
  bench/ab_compare.py B B --baseline-env QUICKSAND_KERNEL=x86-64
and the -arg options pass one more option of quicksand_bench_run to one side only: the wet step
against the dry one, in one binary, is
  bench/ab_compare.py B B --change-arg=--pore-water=1e7 --change-arg=--cells-per-part=33

Build the baseline from a worktree of the commit before the change, e.g.
  git worktree add /tmp/base COMMIT && cmake -S /tmp/base -B /tmp/base/build -G Ninja \\
    -DCMAKE_BUILD_TYPE=Release -DQUICKSAND_WITH_PARAVIEW=OFF && \\
    cmake --build /tmp/base/build --target quicksand_bench_run
Quote the ratio, measured with nothing else running; the absolute seconds are the machine's.
"""
import argparse, json, os, statistics, subprocess, sys

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PACKINGS = {2000: os.path.join(REPO, 'tests', 'data', 'packing5k_2000.txt'),
            14000: os.path.join(REPO, 'bench', 'peers', 'packing5k_14000.txt')}


def run_once(binary, packing, args, env=None, extra=()):
    command = [binary, '--packing', packing, '--steps', str(args.steps), '--threads', str(args.threads)]
    if args.pore_water is not None:
        command += ['--pore-water', str(args.pore_water)]
    command += list(extra)
    done = subprocess.run(command, capture_output=True, text=True, env=dict(os.environ, **(env or {})))
    if done.returncode != 0:
        sys.exit(f'ab_compare: {" ".join(command)} exited {done.returncode}:\n{done.stderr}')
    lines = [l for l in done.stdout.splitlines() if l.startswith('RESULT ')]
    if not lines:
        sys.exit(f'ab_compare: {" ".join(command)} printed no RESULT line')
    return json.loads(lines[-1][len('RESULT '):])['loop_s']


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('baseline')
    parser.add_argument('change')
    parser.add_argument('--N', default='2000,14000', help='packings by grain count: 2000, 14000')
    parser.add_argument('--steps', type=int, default=2000)
    parser.add_argument('--runs', type=int, default=5)
    parser.add_argument('--threads', type=int, default=1)
    parser.add_argument('--pore-water', type=float, default=None, help='Kw (Pa); default: dry')
    parser.add_argument('--out', help='the times and medians as JSON')
    parser.add_argument('--baseline-env', action='append', default=[], metavar='NAME=VALUE')
    parser.add_argument('--change-env', action='append', default=[], metavar='NAME=VALUE')
    parser.add_argument('--baseline-arg', action='append', default=[], metavar='OPTION')
    parser.add_argument('--change-arg', action='append', default=[], metavar='OPTION')
    args = parser.parse_args()
    envs = {}
    for which in ('baseline', 'change'):
        pairs = getattr(args, which + '_env')
        if any('=' not in p for p in pairs):
            sys.exit(f'ab_compare: --{which}-env {pairs}: expected NAME=VALUE')
        envs[which] = dict(p.split('=', 1) for p in pairs)
    for b in (args.baseline, args.change):
        if not os.access(b, os.X_OK):
            sys.exit(f'ab_compare: {b}: not an executable (expected a quicksand_bench_run)')
    report = {}
    for n in (int(x) for x in args.N.split(',')):
        if n not in PACKINGS:
            sys.exit(f'ab_compare: --N {n}: expected one of {sorted(PACKINGS)}')
        times = {'baseline': [], 'change': []}
        for r in range(args.runs):
            order = ['baseline', 'change'] if r % 2 == 0 else ['change', 'baseline']
            for which in order:
                times[which].append(run_once(getattr(args, which), PACKINGS[n], args, envs[which],
                                             getattr(args, which + '_arg')))
        base, change = statistics.median(times['baseline']), statistics.median(times['change'])
        fastest = min(times['change']) / min(times['baseline'])
        report[n] = {'times': times, 'median_baseline_s': base, 'median_change_s': change, 'ratio': change / base,
                     'fastest_ratio': fastest}
        print(f'N = {n}: baseline {base:.3f} s, change {change:.3f} s (medians of {args.runs}), '
              f'ratio change/baseline {change / base:.3f}; fastest runs\' ratio {fastest:.3f}', flush=True)
    if args.out:
        with open(args.out, 'w') as f:
            json.dump(report, f, indent=2)


if __name__ == '__main__':
    main()
