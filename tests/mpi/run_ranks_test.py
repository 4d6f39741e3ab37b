#!/usr/bin/env python3
"""`mpiexec -n K quicksand run` against one process (docs/architecture.md, "Ranks").

usage: run_ranks_test.py QUICKSAND MPIEXEC WORKDIR

A dry scene (tests/data/ranks_compress.toml) run by one process, then on 1, 2, 3 and 4 ranks:
series.csv and grains.csv byte for byte the same, run.json naming the ranks; a dry triaxial run
(tests/data/ranks_triaxial.toml) on 2 ranks, both stages' files the same. A continuation across
ranks: the run stopped by a signal to one rank of two (both stop at one step, the checkpoint
whole, exit 130), continued on three, gives the same files. The wet shear
(tests/data/ranks_wet_triaxial.toml) of one process's compressed sample on 1-4 ranks, a draining
shear of it stopped on 2 and continued on 3: the same files. What the ranks do not do yet
(remeshing) is refused before a step, naming it. Prints
"run_ranks_test: passed" or what failed.
"""
import csv, json, os, shutil, signal, subprocess, sys, time

HERE = os.path.dirname(os.path.abspath(__file__))
DATA = os.path.join(os.path.dirname(HERE), 'data')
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
    for name in ('series.csv', 'grains.csv'):
        a, b = os.path.join(reference, name), os.path.join(other, name)
        if not os.path.exists(b):
            fail(f'{what}: no {name}')
        elif read(a) != read(b):
            fail(f'{what}: {name} differs from the one-process run')


def interrupt_one_rank(cmd, out):
    """Runs cmd (2 ranks) and, once it has written a checkpoint, signals one of its ranks: stopped
    first, so the run cannot end before the signal lands, then SIGINT and continued. Both ranks
    must stop at one step with exit 130."""
    job = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env())
    checkpoint = os.path.join(out, 'checkpoint.h5')
    deadline = time.time() + 300
    while not os.path.exists(checkpoint) and job.poll() is None and time.time() < deadline:
        time.sleep(0.005)
    ranks_of_job = subprocess.run(['pgrep', '-P', str(job.pid)], capture_output=True, text=True).stdout.split()
    if job.poll() is None and ranks_of_job:
        rank = int(ranks_of_job[-1])
        os.kill(rank, signal.SIGSTOP)
        os.kill(rank, signal.SIGINT)
        os.kill(rank, signal.SIGCONT)
    log = job.communicate(timeout=300)[0]
    if job.returncode != 130 or 'interrupted at step' not in log:
        fail(f'{" ".join(cmd)} signalled on one rank: exit {job.returncode}, expected 130 and "interrupted at step"\n{log}')


def wet_runs(quicksand, mpiexec, work):
    """The wet shear (tests/data/ranks_wet_triaxial.toml) of one process's compressed sample on 1-4
    ranks; a draining shear of it on 2 ranks, stopped by a signal and continued on 3."""
    wet = os.path.join(DATA, 'ranks_wet_triaxial.toml')
    compressed = os.path.join(work, 'wet_one')
    run(command(quicksand, mpiexec, 0, wet, '-o', compressed), 0)
    with open(os.path.join(compressed, 'series.csv')) as f:
        rows = list(csv.DictReader(f))
    if len(rows) < 8 or float(rows[-1]['u_b']) < 1000.0:
        fail(f'the wet shear: {len(rows)} rows, u_b = {rows[-1]["u_b"] if rows else None} Pa at the end; expected '
             '8 rows or more and a pore pressure above 1 kPa')
    for ranks in (1, 2, 3, 4):
        out = os.path.join(work, f'wet_ranks{ranks}')
        run(command(quicksand, mpiexec, ranks, wet, '--from', compressed, '-o', out), 0)
        same_files(compressed, out, f'the wet shear on {ranks} ranks')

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
    interrupt_one_rank(command(quicksand, mpiexec, 2, draining, '--from', compressed, '-o', out), out)
    run(command(quicksand, mpiexec, 3, draining, '--from', compressed, '-o', out, '--restart',
                os.path.join(out, 'checkpoint.h5')), 0)
    same_files(drained_one, out, 'the draining shear stopped on 2 ranks, continued on 3')


def main():
    quicksand, mpiexec, work = sys.argv[1:4]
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
    interrupt_one_rank(command(quicksand, mpiexec, 2, SCENE, '-o', out), out)
    run(command(quicksand, mpiexec, 3, SCENE, '-o', out, '--restart', os.path.join(out, 'checkpoint.h5')), 0)
    same_files(one, out, 'stopped on 2 ranks, continued on 3')

    wet_runs(quicksand, mpiexec, work)

    # Refused before a step, nothing written: a scene whose pore mesh is rebuilt.
    remeshing = os.path.join(work, 'remeshing.toml')
    with open(remeshing, 'w') as f:
        f.write(read(os.path.join(DATA, 'ranks_wet_triaxial.toml')).decode().replace(
            '[pore_water]\n', '[pore_water]\nremesh_inverted = 0.01\n'))
    refused_dir = os.path.join(work, 'refused')
    refused = run(command(quicksand, mpiexec, 2, remeshing, '-o', refused_dir), 2)
    if ('a run on 2 ranks: the scene\'s pore water remeshes (pore_water.remesh_inverted), which runs on one rank '
            'only so far') not in refused.stderr:
        fail(f'the remeshing scene on 2 ranks: expected the refusal naming remesh_inverted, got\n{refused.stderr}')
    if os.path.exists(os.path.join(refused_dir, 'compression')):
        fail('the refused triaxial run started its compression')
    if refused.stderr.count('a run on 2 ranks') != 1:
        fail(f'the refusal is said once (by the first rank), got\n{refused.stderr}')

    print('run_ranks_test: ' + ('passed' if not FAILURES else f'{len(FAILURES)} failed'))
    return 1 if FAILURES else 0


if __name__ == '__main__':
    sys.exit(main())
