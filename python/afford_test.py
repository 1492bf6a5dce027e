"""Tests of the afford Python module (python/, docs/PYTHON.md).

Run by ctest (python/CMakeLists.txt), one ctest entry per TestCase class, from
the repository root with PYTHONPATH set to the folder of the built module:
    PYTHONPATH=build/python /usr/bin/python3 python/afford_test.py [TestCase]
"""
import gc
import json
import os
import sys
import tempfile
import unittest

import numpy as np

import afford

DATA = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "data")
MOSD = os.path.join(DATA, "clouds", "mosd_learn33.pcd")
DEMO = os.path.join(DATA, "scenes", "demo_scene.json")

# A handrail (cylinder, id 1) and a table top (plane, id 2), small enough to
# rebuild from the memory in well under a second.
SMALL_SCENE = json.dumps({
    "schema": "afford.primitives/1", "up": [0, 0, 1],
    "primitives": [
        {"id": 1, "type": "cylinder", "name": "rail", "point": [0, 0, 0.9], "axis": [1, 0, 0],
         "radius": 0.02, "length": 1.0},
        {"id": 2, "type": "plane", "name": "table", "normal": [0, 0, 1], "thickness": 0.03,
         "polygon": [[1, 0, 0.75], [1.8, 0, 0.75], [1.8, 0.6, 0.75], [1, 0.6, 0.75]]}]})


def data_pointer(a):
    return a.__array_interface__["data"][0]


class Environment(unittest.TestCase):
    def test_numpy_is_debians(self):
        # The module is built against /usr/bin/python3 and Debian's NumPy
        # (python3-numpy); a NumPy from pyenv or pip here would mean the test
        # ran under another interpreter than the one the module was built for.
        self.assertTrue(np.__file__.startswith("/usr/lib/python3/dist-packages/"), np.__file__)
        self.assertTrue(afford.__file__.endswith(".so"), afford.__file__)
        self.assertTrue(issubclass(afford.Error, RuntimeError))


class Perception(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.cloud = afford.load_cloud(MOSD)
        cls.from_file = afford.perceive(MOSD)

    def test_file(self):
        per = self.from_file
        self.assertEqual(per.points, 640 * 480)
        self.assertGreater(len(per.primitives), 3)
        self.assertGreater(per.segments, 0)
        labels = per.primitive_of_point
        self.assertEqual(labels.shape, (640 * 480,))
        self.assertEqual(labels.dtype, np.int32)
        self.assertFalse(labels.flags.owndata)
        self.assertFalse(labels.flags.writeable)
        # Every primitive index occurs, nothing beyond the list.
        self.assertEqual(set(np.unique(labels[labels >= 0])), set(range(len(per.primitives))))
        self.assertGreater(per.times["total_ms"], 0)
        # The up vector is a unit vector; every primitive has positive extents.
        self.assertAlmostEqual(float(np.linalg.norm(per.up)), 1.0, places=6)
        self.assertTrue((per.primitives.extents > 0).all())

    def test_cloud_points_are_a_view(self):
        pts = self.cloud.points
        self.assertEqual(pts.shape, (480, 640, 3))
        self.assertEqual(pts.dtype, np.float32)
        self.assertIs(pts.base, self.cloud)
        self.assertEqual(data_pointer(pts), data_pointer(self.cloud.points))
        self.assertEqual(int(np.isnan(pts[..., 0]).sum()), self.cloud.dropped)

    def test_array_gives_the_same_primitives_as_the_file(self):
        # The (H, W, 3) array is organized like the file (identity viewpoint),
        # so perception must give exactly the same primitives.
        pts = np.array(self.cloud.points, dtype=np.float64)  # a copy, other dtype
        per = afford.perceive(pts)
        self.assertEqual(per.primitives.to_json(), self.from_file.primitives.to_json())
        np.testing.assert_array_equal(per.segment_of_point, self.from_file.segment_of_point)
        # Unorganized (N, 3): the default's graph segmentation runs as it is;
        # the organized preset falls back to it, with a note (same segments;
        # its plane boundaries are alpha shapes).
        flat = afford.perceive(pts.reshape(-1, 3)[::4], up=self.from_file.up)
        self.assertEqual(flat.note, "")
        self.assertGreater(len(flat.primitives), 0)
        organized = afford.perceive(pts.reshape(-1, 3)[::4], preset="organized", up=self.from_file.up)
        self.assertIn("graph", organized.note)
        np.testing.assert_array_equal(organized.segment_of_point, flat.segment_of_point)

    def test_bad_arrays(self):
        with self.assertRaisesRegex(afford.Error, r"^points: expected an \(N, 3\)"):
            afford.perceive(np.zeros((10, 2)))
        with self.assertRaisesRegex(afford.Error, "^points: no finite points$"):
            afford.perceive(np.full((10, 3), np.nan))


class Evaluation(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.scene = afford.evaluate(DEMO, "armar3")

    def test_scene(self):
        s = self.scene
        self.assertEqual(s.robot, "armar3")
        self.assertEqual(len(s), 20)
        self.assertEqual(s.primitive_ids, list(range(1, 21)))
        self.assertEqual(s.primitives.names[8], "handrail")
        for name in ("Support", "Lean", "Hold", "Bi-Hold"):
            self.assertIn(name, s.affordances)
        self.assertEqual(s.level("Fixed"), "primitive")
        self.assertEqual(s.level("Hold"), "pose")
        self.assertEqual(s.level("Bi-Hold"), "pair")

    def test_affordances_make_sense(self):
        s = self.scene
        floor, wall, rail = 1, 2, 9
        self.assertGreater(s.stats("Support", floor)["max_e"], 0.5)
        self.assertLess(s.stats("Support", wall)["max_e"], 0.5)
        self.assertGreater(s.stats("Lean", wall)["max_e"], 0.5)
        self.assertGreater(s.stats("Hold", rail)["max_e"], 0.5)
        fixed = s.stats("Fixed", floor)
        self.assertGreater(fixed["b"], fixed["d"])

    def test_same_as_the_summary_file(self):
        # The arrays and the afford.affordances/1 summary come from one evaluation.
        summary = json.loads(self.scene.summary_json())
        rail = next(p for p in summary["primitives"] if p["id"] == 9)
        hold = rail["affordances"]["Hold"]
        self.assertEqual(hold["above_half"], self.scene.stats("Hold", 9)["above_half"])
        self.assertIn("handrail", self.scene.table(["Hold"]))


class Fields(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.scene = afford.evaluate(DEMO, "armar3")

    def test_field_views(self):
        s = self.scene
        f = s.field("Hold", 9)
        n = s.samples(9)
        self.assertEqual(len(f), n)
        for a in (f.b, f.d):
            self.assertEqual(a.shape, (n,))
            self.assertEqual(a.dtype, np.float32)
            self.assertIs(a.base, s)  # a view into the scene, not a copy
            self.assertFalse(a.flags.owndata)
            self.assertFalse(a.flags.writeable)
        self.assertEqual(data_pointer(f.b), data_pointer(s.field("Hold", 9).b))
        self.assertTrue(f.e.flags.owndata)  # computed
        np.testing.assert_allclose(f.u, 1 - f.b - f.d, atol=1e-6)
        np.testing.assert_allclose(f.e, f.b + 0.5 * f.u, atol=1e-6)
        self.assertTrue(((f.b >= 0) & (f.d >= 0) & (f.u >= -1e-6)).all())

    def test_statistics_agree_with_the_fields(self):
        s = self.scene
        for node, prim in (("Hold", 9), ("Support", 1), ("Lean", 2), ("Turn", 19)):
            e = s.field(node, prim).e
            st = s.stats(node, prim)
            self.assertEqual(st["count"], len(e))
            self.assertEqual(st["above_half"], int((e > 0.5).sum()), node)
            self.assertAlmostEqual(st["max_e"], float(e.max()), places=5)

    def test_poses_and_best(self):
        s = self.scene
        pos, rot = s.poses(9)
        n = s.samples(9)
        self.assertEqual((pos.shape, rot.shape), ((n, 3), (n, 4)))
        self.assertEqual((pos.dtype, rot.dtype), (np.float32, np.float32))
        np.testing.assert_allclose(np.linalg.norm(rot, axis=1), 1, atol=1e-5)
        # The handrail is a cylinder of radius 2 cm: every contact is on its surface.
        best = s.best("Hold", 9)
        k = len(best["index"])
        self.assertGreater(k, 0)
        f = s.field("Hold", 9)
        idx = best["index"]
        np.testing.assert_array_equal(best["b"], f.b[idx])
        np.testing.assert_array_equal(best["position"], pos[idx])
        np.testing.assert_array_equal(best["rotation"], rot[idx])
        self.assertTrue((np.diff(best["e"]) <= 0).all())
        self.assertAlmostEqual(float(best["e"][0]), float(f.e.max()), places=5)
        # Scene-wide best: sorted, and with primitive ids.
        everywhere = s.best("Support")
        self.assertTrue(set(everywhere["primitive"]) <= set(s.primitive_ids))
        self.assertTrue((np.diff(everywhere["e"]) <= 0).all())

    def test_best_pairs(self):
        pairs = self.scene.best("Bi-Hold", 9)
        k = len(pairs["b"])
        self.assertGreater(k, 0)
        self.assertEqual(pairs["index"].shape, (k, 2))
        self.assertEqual(pairs["position"].shape, (k, 2, 3))
        self.assertEqual(pairs["rotation"].shape, (k, 2, 4))
        d = np.linalg.norm(pairs["position"][:, 0] - pairs["position"][:, 1], axis=1)
        robot = afford.load_robot("armar3")
        self.assertTrue((d < robot["beta_sh"] + 0.05).all(), d)

    def test_views_outlive_the_scene_variable(self):
        # NumPy holds the scene as the array's base, so dropping every other
        # reference keeps the memory alive.
        scene = afford.evaluate(DEMO, "human", only=["Hold"], bimanual=False)
        b = scene.field("Hold", 9).b
        copy = b.copy()
        del scene
        gc.collect()
        np.testing.assert_array_equal(b, copy)
        self.assertIsInstance(b.base, afford.Evaluation)


class Memory(unittest.TestCase):
    def test_scene_observation_fused_scene_next_pose(self):
        with tempfile.TemporaryDirectory() as tmp:
            path = os.path.join(tmp, "memory.db")
            with afford.Memory(path) as mem:
                sid = mem.add_scene(SMALL_SCENE, "armar3", name="rail and table")
                self.assertEqual([s["id"] for s in mem.scenes()], [sid])
                before = mem.load_scene(sid)
                self.assertEqual(before.observations, 0)
                nxt = before.next_validation("G-Prismatic", primitive=1, seed=3)
                self.assertEqual(nxt["primitive"], 1)
                self.assertEqual(nxt["position"].shape, (3,))
                self.assertIn("C = u + b", nxt["reason"])
                # Validate there: success raises G-Prismatic at that pose.
                e0 = before.field("G-Prismatic", 1).e[nxt["pose"]]
                oid = mem.add_observation(sid, "G-Prismatic", 1, position=nxt["position"],
                                          rotation=nxt["rotation"], outcome="success")
                self.assertGreater(oid, 0)
                log = mem.observations(sid)
                self.assertEqual(len(log), 1)
                self.assertEqual(log[0]["affordance"], "G-Prismatic")
            # Reopen the file: the rebuilt belief includes the observation.
            with afford.Memory(path, create=False) as mem:
                after = mem.load_scene(sid)
                self.assertEqual(after.observations, 1)
                e1 = after.field("G-Prismatic", 1).e[nxt["pose"]]
                self.assertGreater(e1, e0)
                again = after.next_validation("G-Prismatic", primitive=1, seed=3)
                self.assertEqual(again["validated"], 1)
                self.assertNotEqual(again["pose"], nxt["pose"])
                # Whole-primitive expert observation, then a JSON one.
                mem.add_observation(sid, "Movable", 2, outcome="failure", eta=0.9, source="expert")
                mem.add_observation_json(sid, json.dumps({
                    "affordance": "G-Platform", "primitive": 2,
                    "region": {"shape": "sphere", "center": [1.4, 0.3, 0.75], "radius": 0.1},
                    "outcome": "success", "eta": 0.8}))
                self.assertEqual(len(mem.observations(sid)), 3)
                self.assertIn('"schema"', mem.export())
            self.assertTrue(os.path.getsize(path) > 0)

    def test_errors(self):
        with tempfile.TemporaryDirectory() as tmp:
            path = os.path.join(tmp, "m.db")
            with self.assertRaisesRegex(afford.Error, "does not exist"):
                afford.Memory(path, create=False)
            mem = afford.Memory(path)
            sid = mem.add_scene(SMALL_SCENE)
            with self.assertRaisesRegex(afford.Error, "^observation: affordance 'Hodl' is not a node"):
                mem.add_observation(sid, "Hodl", 1, position=[0, 0, 0.92], rotation=[1, 0, 0, 0])
            with self.assertRaisesRegex(afford.Error, "^observation: eta"):
                mem.add_observation(sid, "Hold", 1, position=[0, 0, 0.92], rotation=[1, 0, 0, 0], eta=1.5)
            self.assertEqual(mem.observations(sid), [])  # nothing was written
            fused = mem.load_scene(sid, bimanual=False)
            with self.assertRaisesRegex(afford.Error, "^affordance: 'Bi-Hold' is pair-level"):
                fused.next_validation("Bi-Hold")
            mem.close()
            with self.assertRaisesRegex(afford.Error, "^memory: closed$"):
                mem.scenes()


class Errors(unittest.TestCase):
    def test_bad_inputs_raise_afford_messages(self):
        with self.assertRaisesRegex(afford.Error, r"^nope\.json: cannot open"):
            afford.load_primitives("nope.json")
        bad = SMALL_SCENE.replace('"radius": 0.02', '"radius": -0.1')
        with self.assertRaisesRegex(afford.Error, r"^scene\.json: primitives\[0\]\.radius"):
            afford.parse_primitives(bad, "scene.json")
        with self.assertRaisesRegex(afford.Error, "^unknown robot 'robbie'"):
            afford.evaluate(afford.parse_primitives(SMALL_SCENE), "robbie")
        with self.assertRaisesRegex(afford.Error, r"^missing\.pcd: cannot open"):
            afford.perceive("missing.pcd")
        scene = afford.evaluate(afford.parse_primitives(SMALL_SCENE), "armar3", bimanual=False)
        with self.assertRaisesRegex(afford.Error, r"^primitive: 7 is not in the scene \(ids: 1, 2\)$"):
            scene.field("Hold", 7)
        with self.assertRaisesRegex(afford.Error, "^node: 'Hodl' is not a node"):
            scene.field("Hodl", 1)
        with self.assertRaisesRegex(afford.Error, "^node: 'Fixed' is primitive-level"):
            scene.field("Fixed", 1)
        try:
            afford.load_primitives("nope.json")
        except RuntimeError as e:  # afford.Error is a RuntimeError with the one-line message
            self.assertNotIn("\n", str(e))


if __name__ == "__main__":
    unittest.main(verbosity=2)
