#!/usr/bin/env python3
"""Time Quicksand beside the peer DEM codes (LAMMPS, LIGGGHTS, YADE) on the common benchmark scene.

All configurations run in ONE invocation, interleaved round-robin: each round runs every configuration
once (the starting configuration rotates from round to round), so machine noise hits all of them alike.
Throughput is grain-steps per second = N * steps / (seconds of the timed steps only; start-up, reading and
setup excluded for every code).

Usage (from anywhere; default paths are relative to the repository root):
  bench/compare_peers.py [--N 14000|2000] [--steps 3000] [--runs 5] [--peers lammps,liggghts,yade|none]
                         [--rolling] [--quicksand PATH] [--packing-dir DIR] [--skin METRES]
                         [--results-dir DIR] [--out FILE.json]
Examples:
  bench/compare_peers.py                                   # N=14000, 3000 steps, 5 rounds, all peers
  bench/compare_peers.py --N 2000 --runs 3 --out /tmp/cmp.json
  bench/compare_peers.py --peers none --rolling            # Quicksand only, plain + rolling resistance

Configurations: Quicksand 1 thread, Quicksand 2 threads, each installed peer (1 thread, 'plain' variant);
with --rolling also Quicksand 1 thread with rolling resistance and LAMMPS's 'rolling' variant (granular +
SDS rolling: a different law, a cost comparison only).

Quicksand is run as  QUICKSAND --packing DIR/packing5k_N.txt --steps S --threads T [--rolling] [--skin X]
and must print one line  RESULT {json}  (keys N, steps, threads, rolling, loop_s, setup_s,
grain_steps_per_s, contacts_per_grain, engine_bytes, engine_bytes_per_grain).
Peers are run through DIR/run_peers.py CODE N S VARIANT 1 (one run per call), with $PEERS_RESULTS set to a
fresh folder for this invocation; each run's record is the last line of its TAG.runs.jsonl (field 'loop').
A peer whose program (lmp, liggghts, yade) is not on PATH is skipped with a note; a peer that fails is
dropped from later rounds with a note. Exits non-zero if the Quicksand binary is missing or fails.
Quote the ratios measured side by side, with nothing else running; the absolute figures are machine noise.
"""
import argparse, datetime, json, os, platform, shutil, statistics, subprocess, sys, tempfile, time

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PEER_PROGRAMS = {'lammps': 'lmp', 'liggghts': 'liggghts', 'yade': 'yade'}
PEER_NAMES = {'lammps': 'LAMMPS', 'liggghts': 'LIGGGHTS', 'yade': 'YADE'}
MT_THREADS = 2


def note(msg):
    print('note: ' + msg, file=sys.stderr, flush=True)


def die(msg, code=2):
    print('compare_peers: error: ' + msg, file=sys.stderr, flush=True)
    sys.exit(code)


def tail(text, n=15):
    return '\n'.join(text.rstrip().splitlines()[-n:])


def run_group(cmd, timeout, env=None, stderr=subprocess.PIPE):
    """Run cmd in its own process group; on timeout kill the whole group (run_peers.py's child too).
    Returns (rc, stdout, stderr); rc is -1 on timeout."""
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=stderr, text=True, env=env, start_new_session=True)
    try:
        out, err = p.communicate(timeout=timeout)
        return p.returncode, out, err or ''
    except subprocess.TimeoutExpired:
        os.killpg(p.pid, 9)
        out, err = p.communicate()
        return -1, (out or '') + '\n[timed out after %g s]' % timeout, err or ''
    except KeyboardInterrupt:
        os.killpg(p.pid, 9)
        raise


class Config:
    """One timed configuration: a Quicksand thread count / variant, or a peer code / variant."""

    def __init__(self, key, label, kind, code=None, variant='plain', threads=1, rolling=False):
        self.key, self.label, self.kind, self.code = key, label, kind, code
        self.variant, self.threads, self.rolling = variant, threads, rolling
        self.records, self.failed = [], None


def run_quicksand(cfg, a, packing):
    cmd = [a.quicksand, '--packing', packing, '--steps', str(a.steps), '--threads', str(cfg.threads)]
    if cfg.rolling:
        cmd.append('--rolling')
    if a.skin is not None:
        cmd += ['--skin', repr(a.skin)]
    t0 = time.perf_counter()
    rc, out, err = run_group(cmd, a.timeout)
    wall = time.perf_counter() - t0
    lines = [l for l in out.splitlines() if l.startswith('RESULT ')]
    if rc != 0 or len(lines) != 1:
        die('Quicksand run failed (rc=%d, %d RESULT lines): %s\n--- stdout ---\n%s\n--- stderr ---\n%s'
            % (rc, len(lines), ' '.join(cmd), tail(out), tail(err)))
    try:
        res = json.loads(lines[0][len('RESULT '):])
        loop = float(res['loop_s'])
    except (ValueError, KeyError, TypeError) as e:
        die('cannot parse Quicksand RESULT line (%s): %s' % (e, lines[0]))
    for k, want in (('N', a.N), ('steps', a.steps), ('threads', cfg.threads), ('rolling', cfg.rolling)):
        if k in res and res[k] != want:
            note('Quicksand RESULT has %s=%r, asked for %r (%s)' % (k, res[k], want, cfg.label))
    if loop <= 0:
        die('Quicksand reported loop_s=%r' % loop)
    gsps = a.N * a.steps / loop
    rgs = res.get('grain_steps_per_s')
    if isinstance(rgs, (int, float)) and rgs > 0 and abs(rgs / gsps - 1) > 0.01:
        note('Quicksand grain_steps_per_s %.4g differs from N*steps/loop_s %.4g (%s); using the latter'
             % (rgs, gsps, cfg.label))
    return dict(loop_s=loop, setup_s=res.get('setup_s'), wall_s=wall, grain_steps_per_s=gsps,
                Z=res.get('contacts_per_grain'), engine_bytes=res.get('engine_bytes'),
                engine_bytes_per_grain=res.get('engine_bytes_per_grain'), raw=res, cmd=cmd)


def run_peer(cfg, a, resdir, rnd):
    """One run_peers.py call with RUNS=1; the run's record is the newest line of TAG.runs.jsonl."""
    pk = os.environ.get('PEERS_PACKING', 'packing5k')
    tag = '%s_%d_%d_%s' % (cfg.code, a.N, a.steps, cfg.variant) + ('' if pk == 'packing' else '_' + pk)
    jsonl = os.path.join(resdir, tag + '.runs.jsonl')
    before = sum(1 for _ in open(jsonl)) if os.path.exists(jsonl) else 0
    cmd = [sys.executable, a.run_peers, cfg.code, str(a.N), str(a.steps), cfg.variant, '1']
    env = dict(os.environ, PEERS_RESULTS=resdir)
    t0 = time.perf_counter()
    rc, out, _ = run_group(cmd, a.timeout, env=env, stderr=subprocess.STDOUT)
    wall = time.perf_counter() - t0
    with open(os.path.join(resdir, '%s.round%d.log' % (tag, rnd + 1)), 'w') as f:
        f.write(' '.join(cmd) + '\n' + out)
    raw_out = os.path.join(resdir, tag + '.run0.out')    # run_peers.py names it run0 every call: keep a copy
    if os.path.exists(raw_out):
        shutil.copyfile(raw_out, os.path.join(resdir, '%s.round%d.out' % (tag, rnd + 1)))
    rows = [json.loads(l) for l in open(jsonl)] if os.path.exists(jsonl) else []
    if rc != 0 or len(rows) != before + 1:
        return None, 'run_peers.py %s failed (rc=%d, %d new records):\n%s' % (
            cfg.code, rc, len(rows) - before, tail(out))
    rec = rows[-1]
    summary = None
    for l in out.splitlines():
        if l.startswith('SUMMARY '):
            try:
                summary = json.loads(l[len('SUMMARY '):])
            except ValueError:
                pass
    if summary and (summary.get('N') != a.N or summary.get('steps') != a.steps):
        note('run_peers.py SUMMARY has N=%s steps=%s' % (summary.get('N'), summary.get('steps')))
    loop = float(rec['loop'])
    return dict(loop_s=loop, setup_s=rec.get('setup'), wall_s=wall, grain_steps_per_s=a.N * a.steps / loop,
                Z=rec.get('Z'), raw=rec, cmd=summary.get('cmd') if summary else ' '.join(cmd)), None


def mmm(v):
    return dict(median=statistics.median(v), min=min(v), max=max(v)) if v else None


def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0],
                                 epilog='See the module docstring (head -40 %s) for details.' % __file__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--quicksand', default=os.path.join(REPO, 'build', 'bench', 'quicksand_bench_run'),
                    help='Quicksand bench binary (default: REPO/build/bench/quicksand_bench_run)')
    ap.add_argument('--packing-dir', default=os.path.normpath(os.path.join(REPO, '..', 'shared', 'bench', 'peers')),
                    help='folder with packing5k_N.txt and run_peers.py (default: REPO/../shared/bench/peers)')
    ap.add_argument('--N', type=int, default=14000, choices=(14000, 2000), help='grains (default 14000)')
    ap.add_argument('--steps', type=int, default=3000, help='timed steps per run (default 3000)')
    ap.add_argument('--runs', type=int, default=5, help='rounds; each runs every configuration once (default 5)')
    ap.add_argument('--peers', default='lammps,liggghts,yade',
                    help="comma list of lammps,liggghts,yade, or 'none' (default: all three)")
    ap.add_argument('--rolling', action='store_true',
                    help="also time Quicksand with rolling resistance and LAMMPS's 'rolling' variant (cost only)")
    ap.add_argument('--skin', type=float, default=None, help='pass --skin METRES to Quicksand')
    ap.add_argument('--results-dir', default=None,
                    help='peers write into a new folder peers-DATE-PID inside this one (default: a new temp dir)')
    ap.add_argument('--out', default=None, help='write every raw record and the summary to this JSON file')
    ap.add_argument('--timeout', type=float, default=3600, help='seconds allowed per single run (default 3600)')
    a = ap.parse_args()

    if a.steps <= 0 or a.runs <= 0:
        die('--steps and --runs must be positive')
    a.quicksand = os.path.abspath(a.quicksand)
    if not os.path.isfile(a.quicksand):
        die('Quicksand bench binary not found: %s\n  build it (cmake --build build --target quicksand_bench_run) '
            'or pass --quicksand PATH' % a.quicksand)
    if not os.access(a.quicksand, os.X_OK):
        die('Quicksand bench binary is not executable: %s' % a.quicksand)
    a.packing_dir = os.path.abspath(a.packing_dir)
    packing = os.path.join(a.packing_dir, 'packing5k_%d.txt' % a.N)
    if not os.path.isfile(packing):
        die('packing file not found: %s (see --packing-dir)' % packing)
    a.run_peers = os.path.join(a.packing_dir, 'run_peers.py')

    peers = [] if a.peers.strip().lower() in ('none', '') else [p.strip().lower() for p in a.peers.split(',') if p.strip()]
    bad = [p for p in peers if p not in PEER_PROGRAMS]
    if bad:
        die('unknown peer(s) %s; choose from lammps,liggghts,yade or none' % ','.join(bad))
    notes = []
    if peers and not os.path.isfile(a.run_peers):
        notes.append('run_peers.py not found in %s: all peers skipped' % a.packing_dir)
        peers = []
    avail = []
    for p in peers:
        if shutil.which(PEER_PROGRAMS[p]) is None:
            notes.append('%s skipped: %s is not on PATH (Debian: apt-get install %s)' % (PEER_NAMES[p], PEER_PROGRAMS[p], p))
        else:
            avail.append(p)
    for n in notes:
        note(n)

    cfgs = [Config('qs1', 'Quicksand 1 thread', 'quicksand', threads=1),
            Config('qs%d' % MT_THREADS, 'Quicksand %d threads' % MT_THREADS, 'quicksand', threads=MT_THREADS)]
    if a.rolling:
        cfgs.append(Config('qs1_rolling', 'Quicksand 1 thread rolling', 'quicksand', threads=1, rolling=True))
    for p in avail:
        cfgs.append(Config(p, PEER_NAMES[p], 'peer', code=p))
        if a.rolling and p == 'lammps':
            cfgs.append(Config('lammps_rolling', 'LAMMPS rolling (SDS)', 'peer', code='lammps', variant='rolling'))

    resdir = None
    if any(c.kind == 'peer' for c in cfgs):
        stamp = datetime.datetime.now().strftime('%Y%m%d-%H%M%S')
        if a.results_dir:
            resdir = os.path.join(os.path.abspath(a.results_dir), 'peers-%s-%d' % (stamp, os.getpid()))
            os.makedirs(resdir)
        else:
            resdir = tempfile.mkdtemp(prefix='quicksand-peers-%s-' % stamp)
        print('peer results and raw outputs: %s' % resdir, flush=True)

    ncpu = os.cpu_count()
    if ncpu is not None and ncpu < MT_THREADS:
        notes.append('only %d CPU(s): the %d-thread figure is not meaningful' % (ncpu, MT_THREADS))
        note(notes[-1])
    print('N=%d steps=%d rounds=%d, configurations: %s' % (a.N, a.steps, a.runs, ', '.join(c.label for c in cfgs)),
          flush=True)
    t_start = time.time()
    for rnd in range(a.runs):
        live = [c for c in cfgs if c.failed is None]
        k = rnd % len(live)
        order = live[k:] + live[:k]
        for pos, c in enumerate(order):
            if c.kind == 'quicksand':
                rec, err = run_quicksand(c, a, packing), None
            else:
                rec, err = run_peer(c, a, resdir, rnd)
            if err:
                c.failed = err
                notes.append('%s dropped in round %d: %s (last output: %s; logs in %s)'
                             % (c.label, rnd + 1, err.splitlines()[0].rstrip(':'), err.splitlines()[-1].strip(), resdir))
                note(err)
                continue
            rec.update(config=c.key, round=rnd + 1, position=pos + 1, when=time.strftime('%H:%M:%S'))
            c.records.append(rec)
            print('  round %d/%d  %-28s %8.3f M grain-steps/s  (timed %.3f s)'
                  % (rnd + 1, a.runs, c.label, rec['grain_steps_per_s'] / 1e6, rec['loop_s']), flush=True)

    # ---- summary ----
    summary = {}
    for c in cfgs:
        if not c.records:
            continue
        s = dict(label=c.label, runs=len(c.records), grain_steps_per_s=mmm([r['grain_steps_per_s'] for r in c.records]),
                 loop_s=mmm([r['loop_s'] for r in c.records]))
        z = [r['Z'] for r in c.records if isinstance(r.get('Z'), (int, float))]
        s['Z'] = statistics.median(z) if z else None
        if c.kind == 'quicksand':
            b = [r['engine_bytes_per_grain'] for r in c.records if isinstance(r.get('engine_bytes_per_grain'), (int, float))]
            s['engine_bytes_per_grain'] = statistics.median(b) if b else None
        summary[c.key] = s

    def ratio(num, den, label):
        if num not in summary or den not in summary:
            return None
        r = dict(label=label, of_medians=summary[num]['grain_steps_per_s']['median'] / summary[den]['grain_steps_per_s']['median'])
        # paired per round (same round = same machine state)
        byr = {}
        for c in cfgs:
            if c.key in (num, den):
                for rec in c.records:
                    byr.setdefault(rec['round'], {})[c.key] = rec['grain_steps_per_s']
        per = [d[num] / d[den] for d in byr.values() if num in d and den in d]
        if per:
            r.update(per_round_median=statistics.median(per), per_round_min=min(per), per_round_max=max(per))
        return r

    mt = 'qs%d' % MT_THREADS
    wanted = [('qs1', 'lammps', 'Quicksand 1 thread / LAMMPS'),
              ('qs1', 'liggghts', 'Quicksand 1 thread / LIGGGHTS'),
              ('qs1', 'yade', 'Quicksand 1 thread / YADE'),
              (mt, 'qs1', 'Quicksand %d threads / Quicksand 1 thread' % MT_THREADS)]
    if a.rolling:
        wanted += [('qs1_rolling', 'lammps_rolling', 'Quicksand rolling / LAMMPS rolling (1 thread, cost only)'),
                   ('qs1_rolling', 'qs1', 'Quicksand rolling / Quicksand plain (1 thread)'),
                   ('lammps_rolling', 'lammps', 'LAMMPS rolling / LAMMPS plain')]
    ratios = [r for r in (ratio(*w) for w in wanted) if r]

    print()
    print('N=%d  steps=%d  rounds=%d  (grain-steps/s over the timed steps; %s, %s CPUs)'
          % (a.N, a.steps, a.runs, platform.node(), ncpu))
    print('%-28s %4s %10s %10s %10s %8s %6s' % ('configuration', 'runs', 'median', 'min', 'max', 's/step', 'Z'))
    for c in cfgs:
        s = summary.get(c.key)
        if not s:
            print('%-28s %4d  %s' % (c.label, 0, 'no result'))
            continue
        g = s['grain_steps_per_s']
        print('%-28s %4d %9.3fM %9.3fM %9.3fM %8.2e %6s' % (
            c.label, s['runs'], g['median'] / 1e6, g['min'] / 1e6, g['max'] / 1e6, s['loop_s']['median'] / a.steps,
            '%.2f' % s['Z'] if s['Z'] is not None else '-'))
    print()
    print('%-56s %8s %24s' % ('ratio (grain-steps/s)', 'medians', 'per round [min-max]'))
    for r in ratios:
        pr = ('%.3f [%.3f-%.3f]' % (r['per_round_median'], r['per_round_min'], r['per_round_max'])
              if 'per_round_median' in r else '-')
        print('%-56s %8.3f %24s' % (r['label'], r['of_medians'], pr))
    shown = set()
    for key in ('qs1', mt, 'qs1_rolling'):
        b = summary.get(key, {}).get('engine_bytes_per_grain')
        if b is not None and b not in shown:
            shown.add(b)
            print('Quicksand engine bytes per grain (%s): %.1f' % (summary[key]['label'], b))
    for n in notes:
        print('note: ' + n)

    if a.out:
        doc = dict(args=vars(a), packing=packing, peer_results=resdir, repo=REPO,
                   machine=dict(node=platform.node(), cpus=ncpu, platform=platform.platform(),
                                python=platform.python_version()),
                   started=datetime.datetime.fromtimestamp(t_start).isoformat(timespec='seconds'),
                   elapsed_s=time.time() - t_start,
                   configs=[dict(key=c.key, label=c.label, kind=c.kind, code=c.code, variant=c.variant,
                                 threads=c.threads, rolling=c.rolling, failed=c.failed) for c in cfgs],
                   records=[r for c in cfgs for r in c.records], summary=summary, ratios=ratios, notes=notes)
        with open(a.out, 'w') as f:
            json.dump(doc, f, indent=1)
            f.write('\n')
        print('wrote %s' % a.out)
    if not summary.get('qs1'):
        die('no Quicksand result', 1)


if __name__ == '__main__':
    main()
