#!/usr/bin/env python3
"""The quick loose sample from Python: compressed, then sheared undrained with a callback that
records the stress path and stops the shear once the sample has liquefied; plotted with matplotlib.

usage: liquefaction.py [-o OUT] [--from RUN] [--scene SCENE] [--every K] [--liquefied-below F]

  -o OUT              the run directory (default runs/python_liquefaction)
  --from RUN          shear RUN's compressed sample instead of compressing (`quicksand run --from`)
  --scene SCENE       the triaxial scene (default scenes/quick/loose.toml)
  --every K           steps between callbacks (default 100)
  --liquefied-below F stop once p' < F sigma_c, the scene's confining stress (default 0.05, the
                      cyclic shear's criterion)

Writes OUT/python_path.csv (the callback's rows: step, eps_z, p_eff, q_eff, u_b, exact to the bit)
and OUT/python_path.png (q' and u_b against eps_z, q' against p'). Exit code 0 when the sample
liquefied, 1 when the shear ended without liquefying.
"""
import argparse
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import quicksand  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
COLUMNS = ("step", "eps_z", "p_eff", "q_eff", "u_b")


def arguments():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("-o", "--out", default="runs/python_liquefaction")
    parser.add_argument("--from", dest="from_run", default=None)
    parser.add_argument("--scene", default=os.path.join(HERE, "..", "..", "scenes", "quick", "loose.toml"))
    parser.add_argument("--every", type=int, default=100)
    parser.add_argument("--liquefied-below", type=float, default=0.05)
    return parser.parse_args()


class StressPath:
    """The callback: one row of measures per call in the shear; False (stop) once liquefied."""

    def __init__(self, p_eff_below):
        self.p_eff_below = p_eff_below
        self.rows = []

    def __call__(self, sim, stage):
        if stage != "shear":
            return True
        m = quicksand.measure(sim)
        self.rows.append((sim.step_count, m["eps_z"], m["p_eff"], m["q_eff"], m["u_b"]))
        return m["p_eff"] >= self.p_eff_below


def plot(rows, path):
    eps = [100 * r[1] for r in rows]
    fig, (left, right) = plt.subplots(1, 2, figsize=(10, 4))
    left.plot(eps, [r[3] / 1e3 for r in rows], label="q'")
    left.plot(eps, [r[4] / 1e3 for r in rows], label="u_b")
    left.set_xlabel("eps_z (%)")
    left.set_ylabel("kPa")
    left.legend()
    right.plot([r[2] / 1e3 for r in rows], [r[3] / 1e3 for r in rows])
    right.set_xlabel("p' (kPa)")
    right.set_ylabel("q' (kPa)")
    fig.suptitle("undrained shear of the loose sample, recorded by a Python callback")
    fig.tight_layout()
    fig.savefig(path, dpi=100)


def main():
    args = arguments()
    scene = quicksand.Scene(args.scene)
    sigma_c = scene.confining_stress
    path = StressPath(args.liquefied_below * sigma_c)
    result = quicksand.run(scene, args.out, from_run=args.from_run, overwrite=True, callback=path,
                           every=args.every)
    with open(os.path.join(args.out, "python_path.csv"), "w") as f:
        f.write(",".join(COLUMNS) + "\n")
        for r in path.rows:
            f.write(",".join(repr(v) for v in r) + "\n")
    plot(path.rows, os.path.join(args.out, "python_path.png"))
    liquefied = result["outcome"] == "stopped"
    last = path.rows[-1]
    print(f"liquefaction.py: {result['message']}")
    peak = max(path.rows, key=lambda r: r[3])
    print(f"liquefaction.py: {'liquefied' if liquefied else 'did not liquefy'}: p' = {last[2]:.1f} Pa "
          f"({last[2] / sigma_c:.3f} of sigma_c = {sigma_c:.0f} Pa) at eps_z = {last[1]:.3e}, "
          f"u_b = {last[4]:.1f} Pa; peak q' {peak[3]:.1f} Pa at eps_z = {peak[1]:.3e}; "
          f"{len(path.rows)} rows in {args.out}/python_path.csv, plot {args.out}/python_path.png")
    return 0 if liquefied else 1


if __name__ == "__main__":
    sys.exit(main())
