#!/usr/bin/env python3
"""`import quicksand` (docs/python.md): the module against the `quicksand` command on the same
scenes, bit for bit, and its arrays, measures, checkpoints, callbacks and errors.

usage: module_test.py QUICKSAND_BINARY TESTS_DATA_DIR WORK_DIR   (PYTHONPATH holds build/python)
"""
import os
import shutil
import subprocess
import sys
import threading
import time
import unittest

import numpy as np

import quicksand

BINARY, DATA, WORK = sys.argv[1:4]


def data(name):
    return os.path.join(DATA, name)


def cli_run(scene, out, *extra):
    r = subprocess.run([BINARY, "run", data(scene), "-o", out, "--overwrite", *extra],
                       capture_output=True, text=True)
    if r.returncode != 0:
        raise AssertionError(f"quicksand run {scene} exited {r.returncode}: {r.stderr}")


def same_state(test, a, b):
    for name in ("ids", "positions", "velocities", "angular_velocities", "forces", "torques"):
        test.assertTrue(np.array_equal(getattr(a, name), getattr(b, name)), name)


class CommandEquality(unittest.TestCase):
    """The module runs the engine's own code: the same bits as `quicksand run`."""

    def test_run_matches_the_command(self):
        cli, py = os.path.join(WORK, "cli_pore"), os.path.join(WORK, "py_pore")
        cli_run("tiny_pore.toml", cli)
        result = quicksand.run(quicksand.Scene(data("tiny_pore.toml")), py, overwrite=True, quiet=True)
        self.assertEqual(result["outcome"], "completed")
        self.assertEqual(result["steps"], 200)
        with open(os.path.join(cli, "series.csv")) as f, open(os.path.join(py, "series.csv")) as g:
            self.assertEqual(f.read(), g.read())
        same_state(self, quicksand.Simulation.load(os.path.join(cli, "checkpoint.h5")),
                   quicksand.Simulation.load(os.path.join(py, "checkpoint.h5")))
        # Snapshots as the command writes them, where the module is built with VTK.
        self.assertEqual(os.path.exists(os.path.join(cli, "run.pvd")), os.path.exists(os.path.join(py, "run.pvd")))

    def test_stepping_matches_the_command(self):
        cli = os.path.join(WORK, "cli_compress")
        cli_run("tiny_compress.toml", cli)
        sim = quicksand.Simulation(quicksand.Scene(data("tiny_compress.toml")))
        sim.step(1500)
        sim.step(500)
        self.assertEqual(sim.step_count, 2000)
        same_state(self, sim, quicksand.Simulation.load(os.path.join(cli, "checkpoint.h5")))

    def test_triaxial_callback_and_restart_match_the_uninterrupted_run(self):
        scene = quicksand.Scene(data("tiny_triaxial.toml"))
        whole = os.path.join(WORK, "triaxial_whole")
        calls = []
        result = quicksand.run(scene, whole, overwrite=True, quiet=True, every=2000,
                               callback=lambda sim, stage: calls.append((stage, sim.step_count)))
        self.assertEqual(result["outcome"], "axial_strain")
        stages = [c[0] for c in calls]
        self.assertIn("compression", stages)
        self.assertIn("shear", stages)
        self.assertEqual(stages, sorted(stages))  # every compression call before every shear call
        # Stopped by its callback in the shear, then continued: the uninterrupted run's bits.
        split = os.path.join(WORK, "triaxial_split")
        shear_calls = []

        def stop_at_second(sim, stage):
            if stage == "shear":
                shear_calls.append(sim.step_count)
            return len(shear_calls) < 2

        stopped = quicksand.run(scene, split, overwrite=True, quiet=True, every=2000, callback=stop_at_second)
        self.assertEqual(stopped["outcome"], "stopped")
        self.assertIn("resume with --restart", stopped["message"])
        checkpoint = os.path.join(split, "checkpoint.h5")
        self.assertEqual(quicksand.Simulation.load(checkpoint).step_count, shear_calls[1])
        quicksand.run(scene, split, restart=checkpoint, quiet=True)
        same_state(self, quicksand.Simulation.load(os.path.join(whole, "checkpoint.h5")),
                   quicksand.Simulation.load(checkpoint))
        with open(os.path.join(whole, "series.csv")) as f, open(os.path.join(split, "series.csv")) as g:
            self.assertEqual(f.read(), g.read())


class Arrays(unittest.TestCase):
    def setUp(self):
        self.sim = quicksand.Simulation(quicksand.Scene(data("tiny_pore.toml")))

    def test_views_share_the_engines_memory(self):
        v = self.sim.velocities
        self.assertEqual(v.shape, (len(self.sim), 3))
        self.assertTrue(np.shares_memory(v, self.sim.velocities))
        self.sim.step(10)
        self.assertGreater(quicksand.final_measures(self.sim)["kinetic_energy"], 0.0)
        v[:] = 0.0
        self.sim.angular_velocities[:] = 0.0
        self.assertEqual(quicksand.final_measures(self.sim)["kinetic_energy"], 0.0)
        with self.assertRaises(ValueError):
            self.sim.radii[0] = 1.0  # read-only: masses follow from radii

    def test_contacts_give_the_christoffersen_stress(self):
        self.sim.step(50)
        c = self.sim.contacts()
        grain = c["wall"] < 0
        self.assertGreater(grain.sum(), 2 * len(self.sim))
        lengths = self.sim.box_lengths
        lo = np.array([0.25 * l for l in lengths])
        hi = np.array([0.75 * l for l in lengths])
        inside = grain & np.all((c["contact_point"] >= lo) & (c["contact_point"] < hi), axis=1)
        f = c["normal_force"][inside] + c["tangential_force"][inside]
        sigma = np.einsum("ki,kj->ij", f, c["branch"][inside]) / np.prod(hi - lo)
        sigma = 0.5 * (sigma + sigma.T)
        region = quicksand.stress(self.sim, box=(lo.tolist(), hi.tolist()))
        np.testing.assert_allclose(region, sigma, rtol=1e-9, atol=1e-9 * np.abs(sigma).max())
        p, q = quicksand.invariants(region)
        self.assertAlmostEqual(p, np.trace(region) / 3, delta=1e-9 * abs(p))
        self.assertGreater(p, 1e3)  # the packing is at 5 kPa

    def test_pore_arrays_give_the_bulk_pressure(self):
        self.sim.step(100)
        pore = self.sim.pore()
        n_cells = pore["cells"].shape[0]
        self.assertEqual(pore["cells"].shape, (n_cells, 4))
        parts = pore["part_pressure"]
        np.testing.assert_array_equal(pore["cell_pressure"], parts[pore["partition"]])
        u_v = (pore["cell_pressure"] * pore["cell_volume"]).sum() + pore["layer"]["pressure"] * pore["layer"]["volume"]
        m = quicksand.measure(self.sim)
        self.assertAlmostEqual(m["u_b"], u_v / np.prod(self.sim.box_lengths), delta=1e-9 * abs(m["u_b"]))
        # Each part's pressure is Kw times its volume change (docs/physics.md section 3).
        expected = -pore["kw"] * (pore["part_volume"] - pore["part_reference_volume"]) / pore["part_reference_volume"]
        np.testing.assert_allclose(parts, expected, rtol=1e-9, atol=1e-9 * np.abs(parts).max())
        # Undrained: every part stores its reference volume and nothing has left.
        np.testing.assert_array_equal(pore["part_water"], pore["part_reference_volume"])
        self.assertEqual(pore["drained"], 0.0)
        self.assertEqual(pore["remeshes"], 0)
        self.assertIsNone(quicksand.Simulation(quicksand.Scene(data("tiny_compress.toml"))).pore())

    def test_measure_has_the_series_columns(self):
        m = quicksand.measure(self.sim)
        for name in ("step", "eps_z", "p", "q", "p_eff", "q_eff", "u_b", "cn", "cn_mech", "cycle"):
            self.assertIn(name, m)
        self.assertEqual(m["stress"].shape, (3, 3))
        # p' is the Christoffersen stress's, p the walls' (docs/physics.md section 4).
        self.assertEqual(m["p_eff"], quicksand.invariants(m["stress"])[0])
        self.assertEqual(m["p"], quicksand.invariants(m["wall_stress"])[0])
        self.assertEqual(m["step"], self.sim.step_count)

    def test_walls_are_settable(self):
        top = self.sim.walls[5]
        self.assertEqual((top.name, top.control), ("z_max", "servo"))
        top.target_stress = 8e3
        self.assertEqual(self.sim.walls[5].target_stress, 8e3)
        with self.assertRaises(ValueError):
            top.control = "floating"


class Checkpoints(unittest.TestCase):
    def test_save_and_load_continue_alike(self):
        sim = quicksand.Simulation(quicksand.Scene(data("tiny_pore.toml")))
        sim.step(30)
        path = os.path.join(WORK, "saved.h5")
        sim.save(path)
        loaded = quicksand.Simulation.load(path)
        same_state(self, sim, loaded)
        sim.step(40)
        loaded.step(40)
        same_state(self, sim, loaded)
        np.testing.assert_array_equal(sim.pore()["part_pressure"], loaded.pore()["part_pressure"])

    def test_a_corrupt_checkpoint_is_named(self):
        path = os.path.join(WORK, "corrupt.h5")
        with open(path, "wb") as f:
            f.write(b"not hdf5 at all")
        with self.assertRaises(quicksand.CheckpointError) as e:
            quicksand.Simulation.load(path)
        self.assertIn(path, str(e.exception))


class Callbacks(unittest.TestCase):
    def test_a_lent_state_is_refused_after_its_call(self):
        kept = []
        quicksand.run(quicksand.Scene(data("tiny_compress.toml")), os.path.join(WORK, "lent"), overwrite=True,
                      quiet=True, every=500, callback=lambda sim, stage: kept.append((sim, sim.positions)))
        sim, positions = kept[0]
        self.assertFalse(sim.owned)
        self.assertEqual(positions.shape, (60, 3))  # a copy: still readable
        with self.assertRaisesRegex(RuntimeError, "lent to a run's callback"):
            sim.positions
        with self.assertRaises(RuntimeError):
            sim.walls[0].stress

    def test_an_exception_stops_the_run_and_keeps_its_files(self):
        out = os.path.join(WORK, "raised")

        def fail(sim, stage):
            if sim.step_count >= 1000:
                raise ZeroDivisionError("from the callback")

        with self.assertRaisesRegex(ZeroDivisionError, "from the callback"):
            quicksand.run(quicksand.Scene(data("tiny_compress.toml")), out, overwrite=True, quiet=True,
                          every=500, callback=fail)
        self.assertEqual(quicksand.Simulation.load(os.path.join(out, "checkpoint.h5")).step_count, 1000)
        self.assertTrue(os.path.exists(os.path.join(out, "run.json")))

    def test_the_callback_sees_a_settable_state(self):
        out = os.path.join(WORK, "servo")

        def raise_target(sim, stage):
            for w in sim.walls:
                w.target_stress = 6e3

        quicksand.run(quicksand.Scene(data("tiny_compress.toml")), out, overwrite=True, quiet=True, every=100,
                      callback=raise_target)
        final = quicksand.Simulation.load(os.path.join(out, "checkpoint.h5"))
        self.assertEqual([w.target_stress for w in final.walls], [6e3] * 6)


class Errors(unittest.TestCase):
    def test_a_bad_scene_file_names_file_line_and_key(self):
        with self.assertRaisesRegex(quicksand.SceneError,
                                    r"bad_scene.toml:7:[0-9]+: key 'material.restitution': expected a "
                                    r"restitution coefficient in \(0, 1\], got 1.5"):
            quicksand.Scene(data("bad_scene.toml"))

    def test_a_dict_gets_the_files_checks(self):
        tables = {"grains": {"count": 10, "radius": [0.45e-3, 0.9e-3], "solid_fraction": 0.3},
                  "walls": {"all": {"control": "servo", "stress": 5e3}}, "run": {"steps": np.int64(20)}}
        sim = quicksand.Simulation(quicksand.Scene.from_dict(tables))
        sim.step(20)
        self.assertEqual(len(sim), 10)
        tables["material"] = {"mu": -0.1}
        with self.assertRaisesRegex(quicksand.SceneError, r"<scene dict>.*'material.mu'"):
            quicksand.Scene.from_dict(tables)
        with self.assertRaisesRegex(quicksand.SceneError, r"key 'run.steps': expected a bool, number"):
            quicksand.Scene.from_dict({"run": {"steps": object()}})

    def test_a_triaxial_scene_names_its_stages(self):
        scene = quicksand.Scene(data("tiny_triaxial.toml"))
        with self.assertRaisesRegex(quicksand.SceneError, r"stages\(\)"):
            quicksand.Simulation(scene)
        compression, shear = scene.stages()
        self.assertEqual(len(quicksand.Simulation(compression)), 300)

    def test_a_run_directory_is_not_overwritten(self):
        out = os.path.join(WORK, "kept")
        scene = quicksand.Scene(data("tiny_compress.toml"))
        quicksand.run(scene, out, overwrite=True, quiet=True)
        with self.assertRaisesRegex(quicksand.RunDirectoryError, "holds a run already"):
            quicksand.run(scene, out, quiet=True)

    def test_bad_arguments(self):
        sim = quicksand.Simulation(quicksand.Scene(data("tiny_compress.toml")))
        with self.assertRaisesRegex(ValueError, "expected a number of steps >= 0"):
            sim.step(-1)
        with self.assertRaisesRegex(ValueError, "expected one region"):
            quicksand.stress(sim)
        with self.assertRaisesRegex(ValueError, "expected hi > lo"):
            quicksand.stress(sim, box=([1, 0, 0], [0, 1, 1]))
        with self.assertRaisesRegex(ValueError, "expected a number of threads >= 1"):
            quicksand.set_threads(0)


class Threads(unittest.TestCase):
    def test_stepping_releases_the_gil(self):
        sim = quicksand.Simulation(quicksand.Scene(data("tiny_pore.toml")))
        stepping = threading.Thread(target=sim.step, args=(3000,))
        ticks = 0
        stepping.start()
        while stepping.is_alive():
            ticks += 1
            time.sleep(0.001)
        stepping.join()
        # Held for the whole call, the GIL would let this loop run only at its ends.
        self.assertGreater(ticks, 50)

    def test_results_do_not_depend_on_threads(self):
        scene = quicksand.Scene(data("tiny_pore.toml"))
        runs = []
        for n in (1, 2):
            quicksand.set_threads(n)
            self.assertEqual(quicksand.threads(), n)
            sim = quicksand.Simulation(scene)
            sim.step(50)
            runs.append(sim)
        same_state(self, *runs)


if __name__ == "__main__":
    shutil.rmtree(WORK, ignore_errors=True)
    os.makedirs(WORK)
    result = unittest.main(argv=[sys.argv[0], "-v"], exit=False).result
    print("module_test: passed" if result.wasSuccessful() and result.testsRun > 0 else "module_test: FAILED")
    sys.exit(0 if result.wasSuccessful() else 1)
