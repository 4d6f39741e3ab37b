#!/usr/bin/env python3
"""`quicksand run --catalyst` (docs/catalyst.md) end to end: examples/catalyst/stress_and_frame.py
in situ during the wet tiny_pore.toml run, its Christoffersen stress of the central box equal to
the plugin's on the snapshots the run wrote of the same steps (pvbatch, bit for bit), its frames
real images; a script that cannot load, one that fails in the run and a missing one are named,
exit 2, the failing one with its checkpoint kept; Catalyst Live with no ParaView listening does
not hold the run up.

usage: catalyst_test.py QUICKSAND PLUGIN EXAMPLE SNAPSHOT_STRESS_PY RUN_PVBATCH_SH DATA_DIR WORK_DIR
"""
import csv
import os
import shutil
import subprocess
import sys
import time

import matplotlib

matplotlib.use("Agg")
import matplotlib.image  # noqa: E402

QUICKSAND, PLUGIN, EXAMPLE, SNAPSHOT_STRESS, RUN_PVBATCH, DATA, WORK = sys.argv[1:8]
SCENE = os.path.join(DATA, "tiny_pore.toml")
EVERY = 100  # tiny_pore.toml writes snapshots every 100 steps: the two meet at 100 and 200
failures = []


def check(ok, what):
    if not ok:
        failures.append(what)
        print(f"catalyst_test: FAIL: {what}", flush=True)


def quicksand_run(out, script, extra_env=None, attempts=3):
    """The run under its own Xvfb; a crash (no X, a dropped connection) is tried again, never an
    exit of 0 or 2."""
    env = dict(os.environ, QUICKSAND_PLUGIN=PLUGIN, QUICKSAND_CATALYST_OUT=os.path.join(out, "catalyst"))
    env.update(extra_env or {})
    for attempt in range(attempts):
        shutil.rmtree(out, ignore_errors=True)
        display = 100 + (os.getpid() + 997 * attempt) % 30000
        r = subprocess.run(["xvfb-run", "-a", "-n", str(display), "-s", "-screen 0 1280x1024x24", QUICKSAND, "run",
                            SCENE, "-o", os.path.join(out, "run"), "--catalyst", script, "--catalyst-every",
                            str(EVERY)], env=env, capture_output=True, text=True, timeout=300)
        if r.returncode in (0, 2):
            return r
        print(f"catalyst_test: attempt {attempt + 1} exited {r.returncode}; again\n{r.stderr[-1500:]}", flush=True)
        time.sleep(2)
    return r


def in_situ_equals_the_snapshots():
    out = os.path.join(WORK, "in_situ")
    r = quicksand_run(out, EXAMPLE)
    check(r.returncode == 0, f"the Catalyst run exited {r.returncode}: {r.stderr[-2000:]}")
    if r.returncode != 0:
        return
    with open(os.path.join(out, "catalyst", "stress.csv")) as f:
        rows = list(csv.DictReader(f))
    check([int(x["step"]) for x in rows] == [100, 200], f"stress.csv steps {[x['step'] for x in rows]}: expected 100, 200")
    check(all(x["stage"] == "run" for x in rows), "the stage of a plain run is 'run'")
    check(all(float(x["p_eff"]) > 1e3 and int(float(x["contacts_in_region"])) > 100 for x in rows),
          "the central box's p' and contacts (the packing is at 5 kPa)")
    for step in (100, 200):
        image = matplotlib.image.imread(os.path.join(out, "catalyst", f"frame_{step:010d}.png"))
        check(image.shape[:2] == (360, 480) and image[..., :3].std() > 0.05, f"frame {step} is a real 480x360 image")
    r = subprocess.run([RUN_PVBATCH, SNAPSHOT_STRESS, PLUGIN, os.path.join(out, "run", "run.pvd"),
                        os.path.join(out, "catalyst", "stress.csv")], capture_output=True, text=True, timeout=300)
    print(r.stdout[-1500:], flush=True)
    check(r.returncode == 0 and "snapshot stress: equal" in r.stdout,
          f"the plugin on the written snapshots differs from the in-situ values (exit {r.returncode}): {r.stderr[-1500:]}")


def bad_scripts_are_named():
    broken = os.path.join(WORK, "broken.py")
    with open(broken, "w") as f:
        f.write("def catalyst_execute(info) oops\n")
    r = quicksand_run(os.path.join(WORK, "broken"), broken)
    check(r.returncode == 2 and f"{broken}: Catalyst could not load the script" in r.stderr,
          f"a script with a syntax error: exit {r.returncode}, {r.stderr[-800:]}")
    check(not os.path.exists(os.path.join(WORK, "broken", "run", "run.json")), "nothing is run with a broken script")

    failing = os.path.join(WORK, "failing.py")
    with open(failing, "w") as f:
        f.write("from paraview.simple import TrivialProducer\nTrivialProducer(registrationName='input')\n"
                "def catalyst_execute(info):\n    raise RuntimeError('a bug in the pipeline')\n")
    out = os.path.join(WORK, "failing")
    r = quicksand_run(out, failing)
    check(r.returncode == 2 and f"{failing}: the Catalyst script failed at step 100" in r.stderr
          and "a bug in the pipeline" in r.stderr and "--restart" in r.stderr,
          f"a script failing in the run: exit {r.returncode}, {r.stderr[-1200:]}")
    m = subprocess.run([QUICKSAND, "measure", os.path.join(out, "run", "checkpoint.h5")], capture_output=True, text=True)
    check(m.returncode == 0 and "step 100" in m.stdout, f"its checkpoint is the state of step 100: {m.stdout[:300]}")

    missing = os.path.join(WORK, "missing.py")
    r = quicksand_run(os.path.join(WORK, "missing"), missing)
    check(r.returncode == 2 and f"{missing}: no such Catalyst script" in r.stderr, f"a missing script: {r.stderr[-500:]}")


def live_without_a_viewer_does_not_wait():
    started = time.monotonic()
    r = quicksand_run(os.path.join(WORK, "live"), EXAMPLE, {"QUICKSAND_CATALYST_LIVE": "1"})
    seconds = time.monotonic() - started
    check(r.returncode == 0, f"Catalyst Live with no ParaView listening: exit {r.returncode}, {r.stderr[-800:]}")
    check(seconds < 120, f"Catalyst Live with no ParaView listening took {seconds:.0f} s")


def main():
    shutil.rmtree(WORK, ignore_errors=True)
    os.makedirs(WORK)
    in_situ_equals_the_snapshots()
    bad_scripts_are_named()
    live_without_a_viewer_does_not_wait()
    print("catalyst_test: FAILED" if failures else "catalyst_test: passed")
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main()
