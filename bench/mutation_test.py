#!/usr/bin/env python3
"""Mutation testing of the physics: small plausible bugs, one at a time, and which tests catch them.

usage: bench/mutation_test.py [--build build] [--exclude REGEX] [--only NAME,...] [-o REPORT.md]

Each mutation replaces one exact piece of the source (a sign, a factor, a dropped term in the
contact law, the pore forces, the stress sums, the servo, the integrator), rebuilds, runs CTest
(by default every test but the slow end-to-end ones: the --exclude regex), records the tests that
fail, and puts the source back (also when interrupted). A mutation that no test catches is a gap in
the suite. The report (markdown) lists each mutation with the tests that caught it; the exit code
is 1 when a mutation survived, 2 when a mutation no longer applies (its source changed: update it
here). The tree must be clean in the mutated files; run from the repository root after a build.
"""
import argparse
import os
import re
import subprocess
import sys
import time

# name, file, exact original (must occur once), mutated, what it models
MUTATIONS = [
    ("contact-normal-sign", "engine/core/contact_batch.hpp",
     "const double normal = viscous - fn;", "const double normal = viscous + fn;",
     "the elastic normal force pulls instead of pushing"),
    ("contact-dashpot-dropped", "engine/core/contact_batch.hpp",
     "const double viscous = -dashpot[k] * vn;", "const double viscous = 0.0 * dashpot[k] * vn;",
     "the normal dashpot left out"),
    ("friction-cap-doubled", "engine/core/contact_batch.hpp",
     "c.kt, c.mu * fn);", "c.kt, 2.0 * c.mu * fn);",
     "the Coulomb cap at 2 mu Fn"),
    ("rolling-cap-halved", "engine/core/contact_batch.hpp",
     "c.rolling_cap_factor * fn);", "0.5 * c.rolling_cap_factor * fn);",
     "the rolling moment capped at half of eta mu R Fn"),
    ("rolling-torque-j-sign", "engine/core/contact_batch.hpp",
     "t_jx -= rj[k] * qx, t_jy -= rj[k] * qy, t_jz -= rj[k] * qz;",
     "t_jx += rj[k] * qx, t_jy += rj[k] * qy, t_jz += rj[k] * qz;",
     "the rolling torque on j with the wrong sign"),
    ("friction-lever-d", "engine/core/contact_batch.hpp",
     "double t_ix = a * cx, t_iy = a * cy, t_iz = a * cz;",
     "double t_ix = d * cx, t_iy = d * cy, t_iz = d * cz;",
     "the friction torque on i with the centre distance as lever"),
    ("pore-pressure-halved", "engine/pore/pore_constraint.cpp",
     "u_part_[p] = -kw_ * (volume - v0_part_[p]) / v0_part_[p];",
     "u_part_[p] = -0.5 * kw_ * (volume - v0_part_[p]) / v0_part_[p];",
     "a part's pressure at half of -Kw eps_v"),
    ("pore-face-force-sign", "engine/pore/pore_constraint.cpp",
     "(u[face.inside] - u[face.outside])",
     "(u[face.outside] - u[face.inside])",
     "the pore forces on the grains reversed"),
    ("layer-pressure-dropped", "engine/pore/pore_constraint.cpp",
     "u_part_[n_parts] = -kw_ * (layer_v_ - *layer_v0_) / *layer_v0_;",
     "u_part_[n_parts] = 0.0 * kw_ * (layer_v_ - *layer_v0_) / *layer_v0_;",
     "the boundary layer drains (its pressure 0)"),
    ("christoffersen-branch-doubled", "engine/core/measure.cpp",
     "return c.touching ? Tensor{outer(c.force(), c.branch)} : Tensor{};",
     "return c.touching ? Tensor{outer(c.force(), 2.0 * c.branch)} : Tensor{};",
     "the whole sample's contact stress with twice the branch vector"),
    ("servo-sign", "engine/core/walls.cpp",
     "wall.inward_speed = std::clamp(-gain * excess,",
     "wall.inward_speed = std::clamp(gain * excess,",
     "a servo wall moves in when its stress is too high"),
    ("wall-stress-area", "engine/core/walls.hpp",
     "double stress(int w) const { return walls[w].force / area(w); }",
     "double stress(int w) const { return walls[w].force / (2.0 * area(w)); }",
     "a wall's stress over twice its area"),
    ("verlet-kick", "engine/core/simulation.cpp",
     "g.velocity[i] += (0.5 * dt * g.inv_mass[i]) * g.force[i];",
     "g.velocity[i] += (0.6 * dt * g.inv_mass[i]) * g.force[i];",
     "the half kick of velocity Verlet 20% too long"),
    ("affine-stretch-sign", "engine/core/walls.cpp",
     "v[a] = -2.0 * stretch_speed(a) * (x[a] - centre) / length(a);",
     "v[a] = 2.0 * stretch_speed(a) * (x[a] - centre) / length(a);",
     "the affine stretch's velocity field reversed"),
    ("checkpoint-digest-unchecked", "engine/io/checkpoint.cpp",
     "  r.verify_digests();\n", "\n",
     "a checkpoint read without checking its digests"),
    ("series-not-cut", "engine/io/series.cpp",
     "    cut_series_csv(path, *resume);\n", "\n",
     "a continuation keeps the rows a killed run wrote past its checkpoint"),
    ("cyclic-csr-factor", "engine/protocol/triaxial.cpp",
     "stress ? 2.0 * c.csr * t.stress : c.strain_amplitude", "stress ? c.csr * t.stress : c.strain_amplitude",
     "q's amplitude taken as CSR sigma'_c instead of 2 CSR sigma'_c"),
    ("cyclic-phase-absolute", "engine/core/walls.hpp",
     "return frequency * (static_cast<double>(step - start_step) * dt);",
     "return frequency * (static_cast<double>(step) * dt);",
     "the cycle's phase counted from the run's step 0, not the shear's first step"),
    ("cyclic-range-not-restored", "engine/protocol/runner.cpp",
     "    stored_cycle_ = saved.cycle;\n", "\n",
     "a continued cyclic shear forgets the strain range of the cycle it was in"),
    ("fused-multiply-add", "CMakeLists.txt",
     "INTERFACE -ffp-contract=off)", "INTERFACE -ffp-contract=fast)",
     "the engine compiled with fused multiply-add: the AVX2 and AVX-512 kernels round differently"),
]

DEFAULT_EXCLUDE = "Triaxial|study|scenes|paraview|reliability.scene_fuzz"


def sh(cmd, **kw):
    return subprocess.run(cmd, capture_output=True, text=True, **kw)


def failed_tests(build, exclude, timeout):
    r = sh(["ctest", "--test-dir", build, "-j2", "-E", exclude, "--timeout", str(timeout)])
    return sorted(set(re.findall(r"\d+ - (\S+) \(", r.stdout))), r.stdout


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", default="build")
    ap.add_argument("--exclude", default=DEFAULT_EXCLUDE)
    ap.add_argument("--only", default="")
    ap.add_argument("--timeout", type=int, default=600)
    ap.add_argument("-o", "--output", default="")
    args = ap.parse_args()
    chosen = [m for m in MUTATIONS if not args.only or m[0] in args.only.split(",")]
    for name, path, old, new, _ in chosen:
        if open(path).read().count(old) != 1:
            sys.exit(f"mutation {name}: {path} no longer holds its original exactly once: update it (exit 2)")
    baseline, _ = failed_tests(args.build, args.exclude, args.timeout)
    if baseline:
        sys.exit(f"the unmutated suite fails: {baseline}; fix that first")
    rows, survived = [], []
    for name, path, old, new, what in chosen:
        text = open(path).read()
        started = time.monotonic()
        try:
            open(path, "w").write(text.replace(old, new))
            build = sh(["cmake", "--build", args.build])
            if build.returncode != 0:
                caught = ["(does not compile)"]
            else:
                caught, _ = failed_tests(args.build, args.exclude, args.timeout)
        finally:
            open(path, "w").write(text)
        if not caught:
            survived.append(name)
        rows.append((name, what, path, caught))
        print(f"{name}: {'SURVIVED' if not caught else f'caught by {len(caught)}'} "
              f"({time.monotonic() - started:.0f} s)", flush=True)
        write_report(rows, args)  # after each, so that an interrupted run keeps what it found
    sh(["cmake", "--build", args.build])
    print(write_report(rows, args))
    return 1 if survived else 0


def write_report(rows, args):
    lines = [f"Mutations run with `bench/mutation_test.py` (CTest minus `{args.exclude}`):", "",
             "| mutation | what it models | file | caught by |", "|---|---|---|---|"]
    for name, what, path, caught in rows:
        shown = ", ".join(f"`{t}`" for t in caught[:6]) + (f" and {len(caught) - 6} more" if len(caught) > 6 else "")
        lines.append(f"| {name} | {what} | `{path}` | {shown if caught else '**none: survived**'} |")
    report = "\n".join(lines) + "\n"
    if args.output:
        open(args.output, "w").write(report)
    return report


if __name__ == "__main__":
    sys.exit(main())
