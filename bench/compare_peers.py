#!/usr/bin/env python3
"""Time Quicksand beside the peer DEM codes (LAMMPS, LIGGGHTS, YADE) on the common benchmark scene.

All configurations run in ONE invocation, interleaved round-robin: each round runs every configuration
once (the starting configuration rotates from round to round), so machine noise hits all of them alike.
Throughput is grain-steps per second = N * steps / (seconds of the timed steps only; start-up, reading and
setup excluded for every code).

Usage (from anywhere; default paths are relative to the repository root):
  bench/compare_peers.py [--N 14000|2000] [--steps 3000] [--runs 5] [--peers lammps,liggghts,yade|none]
                         [--rolling] [--ranks K] [--quicksand PATH] [--packing FILE] [--skin METRES]
                         [--results-dir DIR] [--out FILE.json]
Examples:
  bench/compare_peers.py                                   # N=14000, 3000 steps, 5 rounds, all peers
  bench/compare_peers.py --N 2000 --runs 3 --out /tmp/cmp.json
  bench/compare_peers.py --peers none --rolling            # Quicksand only, plain + rolling resistance

Configurations: Quicksand 1 thread, Quicksand 2 threads, each installed peer (1 thread, 'plain' variant);
with --ranks K also Quicksand and LAMMPS on K MPI ranks of one thread (mpiexec -n K: strong scaling,
docs/scaling.md), their parallel efficiency (K ranks / 1 rank / K) side by side;
with --rolling also Quicksand 1 thread with rolling resistance and LAMMPS's 'rolling' variant (granular +
SDS rolling: a different law, a cost comparison only).

The packing (default: tests/data/packing5k_2000.txt, bench/peers/packing5k_14000.txt; bench/peers/README.md
says what they are) is written once as a LAMMPS data file for LAMMPS and LIGGGHTS; YADE reads the text file.
Quicksand is run as  QUICKSAND --packing PACKING --steps S --threads T [--rolling] [--skin X]
and must print one line  RESULT {json}  (keys N, steps, threads, rolling, loop_s, setup_s,
grain_steps_per_s, contacts_per_grain, engine_bytes, engine_bytes_per_grain).
Peers run bench/peers/lammps.in, liggghts.in and yade_run.py, one thread, one run per round; each one's
own timer of the timed steps is the record and its output is kept in the results folder.
A peer whose program (lmp, liggghts, yade) is not on PATH is skipped with a note; a peer that fails is
dropped from later rounds with a note. Exits non-zero if the Quicksand binary is missing or fails.
Quote the ratios measured side by side, with nothing else running; the absolute figures are machine noise.
"""
import argparse, datetime, json, os, platform, re, shutil, statistics, subprocess, sys, tempfile, time

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PEERS_DIR = os.path.join(REPO, 'bench', 'peers')
PACKINGS = {2000: os.path.join(REPO, 'tests', 'data', 'packing5k_2000.txt'),
            14000: os.path.join(PEERS_DIR, 'packing5k_14000.txt')}
DENSITY = 3000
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


def on_ranks(cmd, ranks):
    """cmd under mpiexec on `ranks` ranks of one thread (as itself for one rank)."""
    if ranks == 1:
        return cmd
    return ['mpiexec', '-n', str(ranks), '--bind-to', 'core', '-x', 'OMP_NUM_THREADS=1'] + cmd


def mpi_env():
    # OpenMPI refuses root (as CI and this project's machines run) unless told.
    return dict(os.environ, OMP_NUM_THREADS='1', OMPI_ALLOW_RUN_AS_ROOT='1', OMPI_ALLOW_RUN_AS_ROOT_CONFIRM='1')


def run_group(cmd, timeout, env=None, stderr=subprocess.PIPE):
    """Run cmd in its own process group; on timeout kill the whole group.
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

    def __init__(self, key, label, kind, code=None, variant='plain', threads=1, rolling=False, ranks=1):
        self.key, self.label, self.kind, self.code = key, label, kind, code
        self.variant, self.threads, self.rolling, self.ranks = variant, threads, rolling, ranks
        self.records, self.failed = [], None


def run_quicksand(cfg, a, packing):
    cmd = [a.quicksand, '--packing', packing, '--steps', str(a.steps), '--threads', str(cfg.threads)]
    if cfg.rolling:
        cmd.append('--rolling')
    if a.skin is not None:
        cmd += ['--skin', repr(a.skin)]
    cmd = on_ranks(cmd, cfg.ranks)
    t0 = time.perf_counter()
    rc, out, err = run_group(cmd, a.timeout, env=mpi_env() if cfg.ranks > 1 else None)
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
    for k, want in (('N', a.N), ('steps', a.steps), ('threads', cfg.threads), ('rolling', cfg.rolling),
                    ('ranks', cfg.ranks)):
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


def read_packing(path):
    """The packing's box sides (header 'Lx= Ly= Lz=') and its grains as (x, y, z, r) strings."""
    with open(path) as f:
        header = f.readline()
        grains = [line.split() for line in f if line.strip()]
    box = dict(t.split('=', 1) for t in header.split() if '=' in t)
    try:
        return [box[k] for k in ('Lx', 'Ly', 'Lz')], grains
    except KeyError as e:
        die('%s: the first line must give the box as Lx=.. Ly=.. Lz=.. (no %s)' % (path, e))


def write_lammps_data(packing, path):
    """LAMMPS's and LIGGGHTS's data file of the packing (atom style sphere: id type diameter density
    x y z); the box reaches 5% past the walls so that no grain touching one is lost."""
    sides, grains = read_packing(packing)
    with open(path, 'w') as f:
        f.write('%s as a LAMMPS data file; walls at 0 and Lx, Ly, Lz\n\n' % os.path.basename(packing))
        f.write('%d atoms\n2 atom types\n\n' % len(grains))
        for side, axis in zip(sides, 'xyz'):
            pad = 0.05 * float(side)
            f.write('%r %r %slo %shi\n' % (-pad, float(side) + pad, axis, axis))
        f.write('\nAtoms # sphere\n\n')
        for i, (x, y, z, r) in enumerate(grains, 1):
            f.write('%d 1 %r %d %s %s %s\n' % (i, 2 * float(r), DENSITY, x, y, z))
    return sides


def peer_command(cfg, a, packing, data, sides):
    if cfg.code == 'yade':
        return ['yade', '-j1', '-n', '-x', os.path.join(PEERS_DIR, 'yade_run.py'), packing, str(a.steps)]
    box = []
    for axis, side in zip(('Lx', 'Ly', 'Lz'), sides):
        box += ['-var', axis, side]
    common = ['-var', 'data', data] + box + ['-var', 'nsteps', str(a.steps), '-log', 'none']
    if cfg.code == 'lammps':
        return on_ranks(['lmp', '-in', os.path.join(PEERS_DIR, 'lammps.in'),
                         '-var', 'rolling', '1' if cfg.variant == 'rolling' else '0'] + common, cfg.ranks)
    return ['liggghts', '-in', os.path.join(PEERS_DIR, 'liggghts.in')] + common


def run_peer(cfg, a, packing, data, sides, resdir, rnd):
    """One run of a peer code, one thread; its own timer of the timed steps ('Loop time' in LAMMPS
    and LIGGGHTS, a clock around O.run in YADE) is the record."""
    cmd = peer_command(cfg, a, packing, data, sides)
    t0 = time.perf_counter()
    rc, out, _ = run_group(cmd, a.timeout, env=mpi_env(), stderr=subprocess.STDOUT)
    wall = time.perf_counter() - t0
    with open(os.path.join(resdir, '%s.round%d.log' % (cfg.key, rnd + 1)), 'w') as f:
        f.write(' '.join(cmd) + '\n' + out)
    if cfg.code == 'yade':
        timed = re.findall(r'^TIMED_SECONDS (\S+)', out, re.M)
    else:
        timed = [t for t, n in re.findall(r'Loop time of (\S+) on %d procs for (\d+) steps' % cfg.ranks, out)
                 if int(n) == a.steps]
    contacts = re.findall(r'^CONTACTS_PER_GRAIN (\S+)', out, re.M)
    if rc != 0 or not timed or not contacts:
        return None, '%s failed (rc=%d, no timed steps or contact count in its output):\n%s' % (
            cfg.label, rc, tail(out))
    loop = float(timed[-1])
    return dict(loop_s=loop, setup_s=wall - loop, wall_s=wall, grain_steps_per_s=a.N * a.steps / loop,
                Z=float(contacts[-1]), cmd=' '.join(cmd)), None


def mmm(v):
    return dict(median=statistics.median(v), min=min(v), max=max(v)) if v else None


def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0],
                                 epilog='See the module docstring (head -40 %s) for details.' % __file__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--quicksand', default=os.path.join(REPO, 'build', 'bench', 'quicksand_bench_run'),
                    help='Quicksand bench binary (default: REPO/build/bench/quicksand_bench_run)')
    ap.add_argument('--packing', default=None,
                    help='packing file, header Lx= Ly= Lz= then x y z r lines (default: the packing of N grains)')
    ap.add_argument('--N', type=int, default=14000,
                    help='grains: 2000 or 14000 (the shipped packings), any with --packing (default 14000)')
    ap.add_argument('--steps', type=int, default=3000, help='timed steps per run (default 3000)')
    ap.add_argument('--runs', type=int, default=5, help='rounds; each runs every configuration once (default 5)')
    ap.add_argument('--peers', default='lammps,liggghts,yade',
                    help="comma list of lammps,liggghts,yade, or 'none' (default: all three)")
    ap.add_argument('--rolling', action='store_true',
                    help="also time Quicksand with rolling resistance and LAMMPS's 'rolling' variant (cost only)")
    ap.add_argument('--ranks', type=int, default=1,
                    help='also Quicksand and LAMMPS on this many MPI ranks of one thread (mpiexec; default 1: none)')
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
    if a.packing is None and a.N not in PACKINGS:
        die('no packing of %d grains is shipped (2000, 14000): pass --packing FILE' % a.N)
    packing = os.path.abspath(a.packing or PACKINGS[a.N])
    if not os.path.isfile(packing):
        die('packing file not found: %s (see --packing)' % packing)
    grains = len(read_packing(packing)[1])
    if grains != a.N:
        die('%s holds %d grains, not --N %d' % (packing, grains, a.N))

    peers = [] if a.peers.strip().lower() in ('none', '') else [p.strip().lower() for p in a.peers.split(',') if p.strip()]
    bad = [p for p in peers if p not in PEER_PROGRAMS]
    if bad:
        die('unknown peer(s) %s; choose from lammps,liggghts,yade or none' % ','.join(bad))
    notes = []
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
    if a.ranks > 1:
        if shutil.which('mpiexec') is None:
            die('--ranks needs mpiexec on PATH (Debian: openmpi-bin)')
        cfgs.append(Config('qs_ranks', 'Quicksand %d ranks' % a.ranks, 'quicksand', ranks=a.ranks))
    for p in avail:
        cfgs.append(Config(p, PEER_NAMES[p], 'peer', code=p))
        if a.ranks > 1 and p == 'lammps':
            cfgs.append(Config('lammps_ranks', 'LAMMPS %d ranks' % a.ranks, 'peer', code='lammps', ranks=a.ranks))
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
        data = os.path.join(resdir, 'packing_%d.data' % a.N)
        sides = write_lammps_data(packing, data)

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
                rec, err = run_peer(c, a, packing, data, sides, resdir, rnd)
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
    if a.ranks > 1:
        wanted += [('qs_ranks', 'qs1', 'Quicksand %d ranks / Quicksand 1 thread' % a.ranks),
                   ('lammps_ranks', 'lammps', 'LAMMPS %d ranks / LAMMPS 1 rank' % a.ranks),
                   ('qs_ranks', 'lammps_ranks', 'Quicksand %d ranks / LAMMPS %d ranks' % (a.ranks, a.ranks))]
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
