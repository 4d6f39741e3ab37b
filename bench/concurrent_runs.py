#!/usr/bin/env python3
"""Runs alone and side by side: what a team of threads gains alone and costs beside another run.

Shears one compressed sample (`quicksand run SCENE --from RUN`) in four ways, ROUNDS times each,
round-robin: alone on one thread (-j 1), alone on THREADS (-j THREADS), two at once on one thread
each, two at once on THREADS each. Prints each way's median wall time of the stage (run.json's
timing.seconds) and its steps on the team (timing.team_steps, TeamChoice), and checks that every
run's series.csv is the same bytes as the first's.

  bench/concurrent_runs.py --from runs/demo [--scene scenes/quick/loose.toml] [--threads 2]
                           [--rounds 3] [--quicksand build/apps/quicksand]
Quote the ratios, measured with nothing else running.
"""
import argparse, filecmp, json, os, statistics, subprocess, sys, tempfile

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def start(args, threads, out):
    command = [args.quicksand, '-j', str(threads), 'run', args.scene, '--from', args.sample, '-o', out, '--overwrite']
    return subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)


def finish(process, out):
    _, err = process.communicate()
    if process.returncode != 0:
        sys.exit('concurrent_runs: a run failed (exit %d): %s' % (process.returncode, err.strip()[-500:]))
    timing = json.load(open(os.path.join(out, 'run.json')))['timing']
    return timing['seconds'], timing['team_steps']


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('--from', dest='sample', required=True, help='a run directory with a compressed sample')
    parser.add_argument('--scene', default=os.path.join(REPO, 'scenes', 'quick', 'loose.toml'))
    parser.add_argument('--threads', type=int, default=2)
    parser.add_argument('--rounds', type=int, default=3)
    parser.add_argument('--quicksand', default=os.path.join(REPO, 'build', 'apps', 'quicksand'))
    args = parser.parse_args()
    if not os.access(args.quicksand, os.X_OK):
        sys.exit('concurrent_runs: %s is not an executable (build it first)' % args.quicksand)
    ways = [('alone, -j 1', 1, 1), ('alone, -j %d' % args.threads, args.threads, 1),
            ('two at once, -j 1 each', 1, 2), ('two at once, -j %d each' % args.threads, args.threads, 2)]
    seconds = {w[0]: [] for w in ways}
    team = {w[0]: [] for w in ways}
    with tempfile.TemporaryDirectory() as tmp:
        reference = None
        for r in range(args.rounds):
            for k in range(len(ways)):
                name, threads, copies = ways[(k + r) % len(ways)]
                outs = [os.path.join(tmp, 'run%d' % c) for c in range(copies)]
                running = [start(args, threads, out) for out in outs]
                for process, out in zip(running, outs):
                    s, t = finish(process, out)
                    seconds[name].append(s)
                    team[name].append(t)
                    series = os.path.join(out, 'series.csv')
                    if reference is None:
                        reference = os.path.join(tmp, 'reference.csv')
                        subprocess.run(['cp', series, reference], check=True)
                    elif not filecmp.cmp(series, reference, shallow=False):
                        sys.exit('concurrent_runs: %s differs from the first run\'s series' % name)
    base = statistics.median(seconds[ways[0][0]])
    for name, _, _ in ways:
        m = statistics.median(seconds[name])
        print('%-26s median %7.2f s (%s), %.2f x alone on one thread; steps on the team: %s'
              % (name, m, ', '.join('%.2f' % s for s in seconds[name]), m / base, team[name]))
    print('every series.csv the same bytes')


if __name__ == '__main__':
    main()
