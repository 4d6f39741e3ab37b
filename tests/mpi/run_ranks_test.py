#!/usr/bin/env python3
"""`mpiexec -n K quicksand run` against one process (docs/architecture.md, "Ranks").

usage: run_ranks_test.py QUICKSAND MPIEXEC WORKDIR

A dry scene (tests/data/ranks_compress.toml) run by one process, then on 1, 2, 3 and 4 ranks:
series.csv and grains.csv byte for byte the same, run.json naming the ranks; a dry triaxial run
(tests/data/ranks_triaxial.toml) on 2 ranks, both stages' files the same. A continuation across
ranks: the run stopped by a signal to one rank of two (both stop at one step, the checkpoint
whole, exit 130), continued on three, gives the same files. What the ranks do not do yet (pore
water) is refused before a step, naming it. Prints
"run_ranks_test: passed" or what failed.
"""
import json, os, shutil, signal, subprocess, sys, time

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
        if timing.get('ranks') != ranks or timing.get('threads') != 1:
            fail(f'{ranks} ranks: run.json timing says ranks {timing.get("ranks")}, threads {timing.get("threads")}')

    # A dry triaxial run (affine compression to rest, constant-volume shear): both stages' files.
    triaxial = os.path.join(DATA, 'ranks_triaxial.toml')
    run(command(quicksand, mpiexec, 0, triaxial, '-o', os.path.join(work, 'triaxial_one')), 0)
    run(command(quicksand, mpiexec, 2, triaxial, '-o', os.path.join(work, 'triaxial_ranks')), 0)
    for stage in ('compression', ''):
        same_files(os.path.join(work, 'triaxial_one', stage), os.path.join(work, 'triaxial_ranks', stage),
                   'the triaxial run on 2 ranks' + (', its compression' if stage else ', its shear'))

    # Stopped by SIGINT to one rank of two after its first checkpoint, continued on three.
    out = os.path.join(work, 'continued')
    job = subprocess.Popen(command(quicksand, mpiexec, 2, SCENE, '-o', out), stdout=subprocess.PIPE,
                           stderr=subprocess.STDOUT, text=True, env=env())
    checkpoint = os.path.join(out, 'checkpoint.h5')
    deadline = time.time() + 300
    while not os.path.exists(checkpoint) and job.poll() is None and time.time() < deadline:
        time.sleep(0.05)
    ranks_of_job = subprocess.run(['pgrep', '-P', str(job.pid)], capture_output=True, text=True).stdout.split()
    if job.poll() is None and ranks_of_job:
        os.kill(int(ranks_of_job[-1]), signal.SIGINT)  # one rank only
    log = job.communicate(timeout=300)[0]
    if job.returncode != 130 or 'interrupted at step' not in log:
        fail(f'the run signalled on one rank: exit {job.returncode}, expected 130 and "interrupted at step"\n{log}')
    run(command(quicksand, mpiexec, 3, SCENE, '-o', out, '--restart', checkpoint), 0)
    same_files(one, out, 'stopped on 2 ranks, continued on 3')

    # Refused before a step, nothing written: the triaxial scene's pore water.
    refused_dir = os.path.join(work, 'refused')
    refused = run(command(quicksand, mpiexec, 2, os.path.join(DATA, 'tiny_triaxial.toml'), '-o', refused_dir), 2)
    if 'a run on 2 ranks: the scene has pore water ([pore_water]), which runs on one rank only so far' not in refused.stderr:
        fail(f'the wet triaxial scene on 2 ranks: expected the refusal naming the pore water, got\n{refused.stderr}')
    if os.path.exists(os.path.join(refused_dir, 'compression')):
        fail('the refused triaxial run started its compression')
    if refused.stderr.count('a run on 2 ranks') != 1:
        fail(f'the refusal is said once (by the first rank), got\n{refused.stderr}')

    print('run_ranks_test: ' + ('passed' if not FAILURES else f'{len(FAILURES)} failed'))
    return 1 if FAILURES else 0


if __name__ == '__main__':
    sys.exit(main())
