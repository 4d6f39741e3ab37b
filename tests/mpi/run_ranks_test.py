#!/usr/bin/env python3
"""`mpiexec -n K quicksand run` against one process (docs/architecture.md, "Ranks").

usage: run_ranks_test.py QUICKSAND MPIEXEC WORKDIR [--no-snapshots]

--no-snapshots: a build without VTK writes no snapshots, so neither the snapshot pieces nor the
blow-up's snapshots are compared (every other case still runs).

A dry scene (tests/data/ranks_compress.toml) run by one process, then on 1, 2, 3 and 4 ranks:
series.csv and grains.csv byte for byte the same, run.json naming the ranks; a dry triaxial run
(tests/data/ranks_triaxial.toml) on 2 ranks, both stages' files the same. A continuation across
ranks: the run stopped by a signal to one rank of two (both stop at one step, the checkpoint
whole, exit 130), continued on three, gives the same files. The wet shear
(tests/data/ranks_wet_triaxial.toml) and the quick loose scene's (scenes/quick/loose.toml) of one
process's compressed sample on 1-4 ranks, a draining shear of the first stopped on 2 and continued
on 3, and a shear whose pore mesh is rebuilt three times on 1-4 ranks and stopped on 2 after a
rebuild, continued on 3: the same files; snapshots in one piece a rank that `quicksand render`
draws as the one-process ones. A blow-up on 2 and 3 ranks writes the one-process run's last good
state. A rank out of memory inside a step ends the job with its message (no hang), and a full
disk on the first rank stops every rank with exit 5; both continue from their checkpoint to the
one-process files. Compared: series.csv, grains.csv and checkpoint.h5, byte for byte. Prints
"run_ranks_test: passed" or what failed.
"""
import csv, json, os, re, resource, shutil, signal, subprocess, sys, time

HERE = os.path.dirname(os.path.abspath(__file__))
DATA = os.path.join(os.path.dirname(HERE), 'data')
REPO = os.path.dirname(os.path.dirname(HERE))
SCENE = os.path.join(DATA, 'ranks_compress.toml')
FAILURES = []


def fail(what):
    FAILURES.append(what)
    print('FAIL: ' + what, flush=True)


def env():
    return dict(os.environ, OMP_NUM_THREADS='1', OMP_WAIT_POLICY='passive',
                OMPI_ALLOW_RUN_AS_ROOT='1', OMPI_ALLOW_RUN_AS_ROOT_CONFIRM='1')


def command(quicksand, mpiexec, ranks, *args):
    base = [quicksand] if ranks == 0 else [mpiexec, '-n', str(ranks), '--oversubscribe', quicksand]
    return base + ['-j', '1', 'run'] + list(args)


def run(cmd, expect):
    done = subprocess.run(cmd, capture_output=True, text=True, env=env(), timeout=600)
    if done.returncode != expect:
        fail(f"{' '.join(cmd)}: exit {done.returncode}, expected {expect}\n{done.stdout}\n{done.stderr}")
    return done


def read(path):
    with open(path, 'rb') as f:
        return f.read()


def same_files(reference, other, what):
    for name in ('series.csv', 'grains.csv', 'checkpoint.h5'):
        a, b = os.path.join(reference, name), os.path.join(other, name)
        if not os.path.exists(b):
            fail(f'{what}: no {name}')
        elif read(a) != read(b):
            fail(f'{what}: {name} differs from the one-process run')


def started_until_checkpoint(cmd, out):
    """cmd started (in a session of its own: a hung job's ranks go with it), once it has written
    out/checkpoint.h5 (or ended, or 300 s passed)."""
    job = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env(),
                           start_new_session=True)
    deadline = time.time() + 300
    while not os.path.exists(os.path.join(out, 'checkpoint.h5')) and job.poll() is None and time.time() < deadline:
        time.sleep(0.005)
    return job


def second_rank(job):
    """The pid of rank 1 of the job mpiexec started, or None once it has ended."""
    for pid in subprocess.run(['pgrep', '-P', str(job.pid)], capture_output=True, text=True).stdout.split():
        try:
            if b'OMPI_COMM_WORLD_RANK=1\0' in read(f'/proc/{pid}/environ'):
                return int(pid)
        except OSError:  # it ended meanwhile
            pass
    return None


def interrupt_one_rank(cmd, out):
    """Runs cmd (2 ranks) and, once it has written a checkpoint, signals one of its ranks: stopped
    first, so the run cannot end before the signal lands, then SIGINT and continued. Both ranks
    must stop at one step with exit 130."""
    job = started_until_checkpoint(cmd, out)
    rank = second_rank(job)
    if job.poll() is None and rank:
        os.kill(rank, signal.SIGSTOP)
        os.kill(rank, signal.SIGINT)
        os.kill(rank, signal.SIGCONT)
    log = job.communicate(timeout=300)[0]
    if job.returncode != 130 or 'interrupted at step' not in log:
        fail(f'{" ".join(cmd)} signalled on one rank: exit {job.returncode}, expected 130 and "interrupted at step"\n{log}')


def stopped_and_continued(quicksand, mpiexec, args, reference, out, what):
    """`quicksand run ARGS -o OUT` on 2 ranks, signalled on one of them after its first
    checkpoint, then continued from it on 3: the files of the run in `reference`."""
    interrupt_one_rank(command(quicksand, mpiexec, 2, *args, '-o', out), out)
    run(command(quicksand, mpiexec, 3, *args, '-o', out, '--restart', os.path.join(out, 'checkpoint.h5')), 0)
    same_files(reference, out, f'{what} stopped on 2 ranks, continued on 3')


def out_of_memory_on_one_rank(quicksand, mpiexec, work, one):
    """The second rank of two runs out of memory inside a step (its address space limited, once the run
    has a checkpoint, to what it holds then): the job ends on every rank with that rank's message,
    naming the step and the checkpoint to resume from, exit 1, and does not hang; continued from
    that checkpoint on 3 ranks, the one-process files."""
    out = os.path.join(work, 'out_of_memory')
    cmd = command(quicksand, mpiexec, 2, SCENE, '-o', out)
    checkpoint = os.path.join(out, 'checkpoint.h5')
    job = started_until_checkpoint(cmd, out)
    rank = second_rank(job)  # not the first: its failures in its writes are a full disk's (exit 5, below)
    if job.poll() is None and rank:
        with open(f'/proc/{rank}/status') as f:
            size = next(int(line.split()[1]) * 1024 for line in f if line.startswith('VmSize:'))
        resource.prlimit(rank, resource.RLIMIT_AS, (size, size))
    try:
        log = job.communicate(timeout=300)[0]
    except subprocess.TimeoutExpired:
        os.killpg(job.pid, signal.SIGKILL)
        fail(f'{" ".join(cmd)} with one rank out of memory: still running after 300 s\n{job.communicate()[0]}')
        return
    said = re.search(r'error after step \d+ on rank 1 of 2: out of memory \(std::bad_alloc\); the job stops on '
                     r'every rank: resume with --restart (\S+) \(its state of step \d+\)', log)
    if job.returncode != 1 or not said or said.group(1) != checkpoint:
        fail(f'{" ".join(cmd)} with one rank out of memory: exit {job.returncode}, expected 1 and "error after step N '
             f'on rank 1 of 2: out of memory ...: resume with --restart {checkpoint} (its state of step M)"\n{log}')
        return
    run(command(quicksand, mpiexec, 3, SCENE, '-o', out, '--restart', checkpoint), 0)
    same_files(one, out, 'the compression continued on 3 ranks after one of 2 ran out of memory')


# Runs a command with its files limited to argv[1] kB, a write past that failing with EFBIG as on a
# full disk (tests/reliability/full_disk_test.py): for the first rank alone.
FULL_DISK = ('import os, resource, signal, sys; kb = int(sys.argv[1]) * 1024; '
             'signal.signal(signal.SIGXFSZ, signal.SIG_IGN); resource.setrlimit(resource.RLIMIT_FSIZE, (kb, kb)); '
             'os.execv(sys.argv[2], sys.argv[2:])')


def full_disk_on_the_first_rank(quicksand, mpiexec, work):
    """The first rank, which alone writes the series, meets a full disk at series.csv (120 kB,
    after the checkpoint of step 400 of tests/data/full_disk.toml): both ranks stop after that step,
    exit 5, the message naming the file and the checkpoint; continued on 2 ranks with room again,
    the one-process files. (60 grains: the second rank owns none.)"""
    scene = os.path.join(DATA, 'full_disk.toml')
    one, out = os.path.join(work, 'full_disk_one'), os.path.join(work, 'full_disk_ranks')
    run(command(quicksand, mpiexec, 0, scene, '-o', one), 0)
    rest = ['-j', '1', 'run', scene, '-o', out]
    cmd = [mpiexec, '--oversubscribe', '-n', '1', sys.executable, '-c', FULL_DISK, '120', quicksand] + rest + \
          [':', '-n', '1', quicksand] + rest
    done = run(cmd, 5)
    checkpoint = os.path.join(out, 'checkpoint.h5')
    expected = (r'quicksand: the series row of step \d+ could not be written \(\S*series.csv: .*\); the run stopped '
                r'at step \d+: resume with --restart ' + re.escape(checkpoint) + r' \(its state of step 400\)')
    if not re.search(expected, done.stdout + done.stderr):
        fail(f'a full disk on the first rank: expected "{expected}", got\n{done.stdout}\n{done.stderr}')
    run(command(quicksand, mpiexec, 2, scene, '-o', out, '--restart', checkpoint), 0)
    same_files(one, out, 'the full-disk run continued on 2 ranks')


def wet_shears(quicksand, mpiexec, work, scene, name, min_rows):
    """A triaxial scene run by one process, then its wet shear of that compressed sample (--from)
    on 1-4 ranks: the one-process files. Returns the one-process run directory."""
    compressed = os.path.join(work, name + '_one')
    run(command(quicksand, mpiexec, 0, scene, '-o', compressed), 0)
    with open(os.path.join(compressed, 'series.csv')) as f:
        rows = list(csv.DictReader(f))
    if len(rows) < min_rows or float(rows[-1]['u_b']) < 1000.0:
        fail(f'{name}: {len(rows)} rows, u_b = {rows[-1]["u_b"] if rows else None} Pa at the end; expected '
             f'{min_rows} rows or more and a pore pressure above 1 kPa')
    for ranks in (1, 2, 3, 4):
        out = os.path.join(work, f'{name}_ranks{ranks}')
        run(command(quicksand, mpiexec, ranks, scene, '--from', compressed, '-o', out), 0)
        same_files(compressed, out, f'the wet shear of {name} on {ranks} ranks')
    return compressed


def wet_runs(quicksand, mpiexec, work, snapshots):
    """The wet shears of tests/data/ranks_wet_triaxial.toml and of the quick loose scene on 1-4
    ranks; a draining shear of the first on 2 ranks, stopped by a signal and continued on 3."""
    wet_shears(quicksand, mpiexec, work, os.path.join(REPO, 'scenes', 'quick', 'loose.toml'), 'loose', 50)
    wet = os.path.join(DATA, 'ranks_wet_triaxial.toml')
    compressed = wet_shears(quicksand, mpiexec, work, wet, 'wet', 8)

    draining = os.path.join(work, 'draining.toml')
    with open(draining, 'w') as f:
        f.write(read(wet).decode().replace('[pore_water]\n', '[pore_water]\nboundary_layer = false\n'
                                           'hydraulic_conductivity = 1.0e-2\ndrained = ["z_max"]\n')
                .replace('[output]\n', '[output]\ncheckpoint_interval = 500\n'))
    drained_one = os.path.join(work, 'draining_one')
    run(command(quicksand, mpiexec, 0, draining, '--from', compressed, '-o', drained_one), 0)
    with open(os.path.join(drained_one, 'series.csv')) as f:
        drained = float(list(csv.DictReader(f))[-1]['drained'])
    if not drained > 0.0:
        fail(f'the draining shear drained {drained} m^3, expected some water out')
    out = os.path.join(work, 'draining_continued')
    stopped_and_continued(quicksand, mpiexec, [draining, '--from', compressed], drained_one, out, 'the draining shear')
    remeshing(quicksand, mpiexec, work, wet, compressed)
    if snapshots:
        snapshot_pieces(quicksand, mpiexec, work, wet, compressed)


def snapshot_pieces(quicksand, mpiexec, work, wet, compressed):
    """The wet shear with a snapshot every 4000 steps on 3 ranks: each snapshot's grains, contacts
    and pores in one piece a rank with their .pvtp / .pvtu, the walls whole; `quicksand render`
    draws the same frames, byte for byte, as of the one-process run (grains, contacts and pores:
    the pieces joined), and names a missing piece."""
    scene = os.path.join(work, 'snapshots.toml')
    with open(scene, 'w') as f:
        f.write(read(wet).decode().replace('[output]\n', '[output]\nsnapshot_interval = 4000\n'))
    one, pieces = os.path.join(work, 'snapshots_one'), os.path.join(work, 'snapshots_ranks3')
    run(command(quicksand, mpiexec, 0, scene, '--from', compressed, '-o', one), 0)
    run(command(quicksand, mpiexec, 3, scene, '--from', compressed, '-o', pieces), 0)
    same_files(one, pieces, 'the shear with snapshots on 3 ranks')
    steps = sorted(d for d in os.listdir(os.path.join(one, 'snapshots')) if not d.endswith('.vtm'))
    if len(steps) < 3 or sorted(os.listdir(os.path.join(pieces, 'snapshots'))) != sorted(os.listdir(os.path.join(one, 'snapshots'))):
        fail(f'the snapshots on 3 ranks: {sorted(os.listdir(os.path.join(pieces, "snapshots")))}, one process '
             f'{sorted(os.listdir(os.path.join(one, "snapshots")))} (expected 3 or more, the same)')
    want = sorted([f'{b}_{r}.{e}' for b, e in (('grains', 'vtp'), ('contacts', 'vtp'), ('pores', 'vtu')) for r in range(3)] +
                  ['grains.pvtp', 'contacts.pvtp', 'pores.pvtu', 'walls.vtp'])
    for step in steps:
        got = sorted(os.listdir(os.path.join(pieces, 'snapshots', step)))
        if got != want:
            fail(f'the snapshot {step} on 3 ranks holds {got}, expected {want}')
    for field in ('pore_pressure', 'coordination', 'partition'):
        frames = {}
        for name, out in (('one', one), ('ranks', pieces)):
            frames[name] = os.path.join(work, f'frames_{field}_{name}')
            run([quicksand, 'render', out, '--field', field, '--frames', 'all', '-o', frames[name]], 0)
        drawn = sorted(os.listdir(frames['one']))
        if len(drawn) != len(steps) or sorted(os.listdir(frames['ranks'])) != drawn:
            fail(f'render --field {field}: frames {sorted(os.listdir(frames["ranks"]))} of the pieces, {drawn} of one process')
        for png in drawn:
            if read(os.path.join(frames['one'], png)) != read(os.path.join(frames['ranks'], png)):
                fail(f'render --field {field}: {png} of the pieces differs from the one-process frame')
    broken = os.path.join(work, 'snapshots_broken')
    shutil.copytree(pieces, broken)
    os.remove(os.path.join(broken, 'snapshots', steps[-1], 'grains_1.vtp'))
    said = run([quicksand, 'render', broken, '-o', os.path.join(work, 'frames_broken')], 2)
    if 'grains_1.vtp' not in said.stderr:
        fail(f'render of a snapshot without one of its pieces: expected the piece named, got\n{said.stderr}')


def remeshing(quicksand, mpiexec, work, wet, compressed):
    """The wet shear with its pore mesh rebuilt whenever a cell turns inside out (three rebuilds)
    on 1-4 ranks, and stopped on 2 ranks after two of them (at its first checkpoint), continued
    on 3: the one-process files, the same rebuilds in run.json."""
    scene = os.path.join(work, 'remeshing.toml')
    with open(scene, 'w') as f:
        f.write(read(wet).decode().replace('[pore_water]\n', '[pore_water]\nremesh_inverted = 0.0\n')
                .replace('[output]\n', '[output]\ncheckpoint_interval = 4000\n'))
    one = os.path.join(work, 'remeshing_one')
    run(command(quicksand, mpiexec, 0, scene, '--from', compressed, '-o', one), 0)

    def rebuilds(out):
        with open(os.path.join(out, 'run.json')) as f:
            remesh = json.load(f)['pore_water'].get('remesh') or {}
        return remesh.get('count'), remesh.get('last_step')
    if not (rebuilds(one)[0] or 0) >= 2:
        fail(f'the remeshing shear rebuilt its mesh {rebuilds(one)[0]} times, expected 2 or more')
    for ranks in (1, 2, 3, 4):
        out = os.path.join(work, f'remeshing_ranks{ranks}')
        run(command(quicksand, mpiexec, ranks, scene, '--from', compressed, '-o', out), 0)
        same_files(one, out, f'the remeshing shear on {ranks} ranks')
        if rebuilds(out) != rebuilds(one):
            fail(f'the remeshing shear on {ranks} ranks: rebuilds {rebuilds(out)}, one process {rebuilds(one)}')
    out = os.path.join(work, 'remeshing_continued')
    stopped_and_continued(quicksand, mpiexec, [scene, '--from', compressed], one, out, 'the remeshing shear')


def blow_up(quicksand, mpiexec, work, snapshots):
    """A step too long for the packing (tests/data/blow_up.toml at dt = 1.2 us, a check every 3
    steps): the energy guard stops it at step 18 with the last good state of step 15, which each
    rank kept its share of; on 2 and 3 ranks the same files (that state's checkpoint, grains and
    snapshot) and exit 3, said once."""
    scene = os.path.join(work, 'blow_up.toml')
    with open(scene, 'w') as f:
        f.write(read(os.path.join(DATA, 'blow_up.toml')).decode()
                .replace('dt = 5e-6', 'dt = 1.2e-6').replace('check_interval = 10', 'check_interval = 3')
                .replace('"packing5k_2000.txt"', json.dumps(os.path.join(DATA, 'packing5k_2000.txt'))))
    one = os.path.join(work, 'blow_up_one')
    done = run(command(quicksand, mpiexec, 0, scene, '-o', one), 3)
    if 'The last good state (step 15)' not in done.stderr + done.stdout:
        fail(f'the blow-up scene: expected its last good state at step 15, got\n{done.stderr}')
    for ranks in (2, 3):
        out = os.path.join(work, f'blow_up_ranks{ranks}')
        done = run(command(quicksand, mpiexec, ranks, scene, '-o', out), 3)
        same_files(one, out, f'the blow-up on {ranks} ranks')
        if (done.stderr + done.stdout).count('the run blew up at step 18') != 1:
            fail(f'the blow-up on {ranks} ranks: expected "the run blew up at step 18" once, got\n{done.stderr}')
        if snapshots and sorted(os.listdir(os.path.join(out, 'snapshots'))) != sorted(os.listdir(os.path.join(one, 'snapshots'))):
            fail(f'the blow-up on {ranks} ranks: its snapshots differ from the one-process run\'s')


def main():
    quicksand, mpiexec, work = sys.argv[1:4]
    snapshots = '--no-snapshots' not in sys.argv[4:]
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    one = os.path.join(work, 'one')
    run(command(quicksand, mpiexec, 0, SCENE, '-o', one), 0)
    rows = read(os.path.join(one, 'series.csv')).count(b'\n')
    if rows < 17:
        fail(f'the one-process run wrote {rows} lines of series.csv, expected 17 rows and a header')
    for ranks in (1, 2, 3, 4):
        out = os.path.join(work, f'ranks{ranks}')
        run(command(quicksand, mpiexec, ranks, SCENE, '-o', out), 0)
        same_files(one, out, f'{ranks} ranks')
        with open(os.path.join(out, 'run.json')) as f:
            timing = json.load(f)['timing']
        if timing.get('ranks') != ranks or timing.get('threads') != 1 or not isinstance(timing.get('rebalances'), int):
            fail(f'{ranks} ranks: run.json timing says ranks {timing.get("ranks")}, threads {timing.get("threads")}, '
                 f'rebalances {timing.get("rebalances")}')

    # A dry triaxial run (affine compression to rest, constant-volume shear): both stages' files.
    triaxial = os.path.join(DATA, 'ranks_triaxial.toml')
    run(command(quicksand, mpiexec, 0, triaxial, '-o', os.path.join(work, 'triaxial_one')), 0)
    run(command(quicksand, mpiexec, 2, triaxial, '-o', os.path.join(work, 'triaxial_ranks')), 0)
    for stage in ('compression', ''):
        same_files(os.path.join(work, 'triaxial_one', stage), os.path.join(work, 'triaxial_ranks', stage),
                   'the triaxial run on 2 ranks' + (', its compression' if stage else ', its shear'))

    # Stopped by SIGINT to one rank of two after its first checkpoint, continued on three.
    out = os.path.join(work, 'continued')
    stopped_and_continued(quicksand, mpiexec, [SCENE], one, out, 'the compression')
    out_of_memory_on_one_rank(quicksand, mpiexec, work, one)
    full_disk_on_the_first_rank(quicksand, mpiexec, work)

    wet_runs(quicksand, mpiexec, work, snapshots)
    blow_up(quicksand, mpiexec, work, snapshots)

    print('run_ranks_test: ' + ('passed' if not FAILURES else f'{len(FAILURES)} failed'))
    return 1 if FAILURES else 0


if __name__ == '__main__':
    sys.exit(main())
