#!/usr/bin/env python3
"""Tests of tools/workflow/scripts/manifest.py: the manifest and config checked up front, each problem
one `FILE:LINE: column: message` (ctest: workflow_manifest, label unit)."""
import os
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "..", "tools", "workflow", "scripts"))
import manifest  # noqa: E402

HEADER = "subject,fixed,moving,side,fixed_kinematics,moving_kinematics,scene\n"


class Manifest(unittest.TestCase):
    def setUp(self):
        self.dir = tempfile.mkdtemp(prefix="jointsynth_manifest_")
        for name in ("calc.stl", "talus.stl", "c.csv", "t.csv", "s.toml", "labels.nii.gz"):
            open(os.path.join(self.dir, name), "w").close()
        os.mkdir(os.path.join(self.dir, "folder.stl"))
        os.symlink("gone.stl", os.path.join(self.dir, "dangling.stl"))

    def write(self, text, mode="w"):
        path = os.path.join(self.dir, "manifest.csv")
        with open(path, mode) as f:
            f.write(text)
        return path

    def error(self, text, env=None, mode="w"):
        path = self.write(text, mode)
        with self.assertRaises(manifest.ManifestError) as caught:
            manifest.read_manifest(path, environ=env or {})
        return str(caught.exception)

    def test_good_rows_resolve_against_the_manifest(self):
        path = self.write(HEADER + "s01,calc.stl,talus.stl,right,c.csv,t.csv,\n"
                          "s02,labels.nii.gz:1,labels.nii.gz:3,left,,,\ns03,,,right,,,s.toml\n")
        rows = manifest.read_manifest(path, environ={})
        self.assertEqual(list(rows), ["s01", "s02", "s03"])
        self.assertEqual(rows["s01"]["fixed"], os.path.join(self.dir, "calc.stl"))
        self.assertEqual(rows["s02"]["moving"], os.path.join(self.dir, "labels.nii.gz") + ":3")
        self.assertEqual(rows["s03"]["scene"], os.path.join(self.dir, "s.toml"))

    def test_subject_names(self):
        for name in (".", "..", ".hidden", "a/b", "a b", "", "x" * 65, "é"):
            msg = self.error(HEADER + "%s,,,right,,,s.toml\n" % name)
            self.assertIn("manifest.csv:2: subject: expected 1 to 64 letters", msg)
        msg = self.error(HEADER + "a,,,right,,,s.toml\nb,,,right,,,s.toml\na,,,left,,,s.toml\n")
        self.assertIn("manifest.csv:4: subject: a appears twice (first on line 2)", msg)

    def test_files_must_exist_up_front(self):
        self.assertIn(":2: fixed: the bone", self.error(HEADER + "a,missing.stl,talus.stl,right,,,\n"))
        self.assertIn("does not exist", self.error(HEADER + "a,missing.stl,talus.stl,right,,,\n"))
        self.assertIn("is not a regular file", self.error(HEADER + "a,folder.stl,talus.stl,right,,,\n"))
        self.assertIn("dangling symbolic link", self.error(HEADER + "a,dangling.stl,talus.stl,right,,,\n"))
        self.assertIn(":2: moving_kinematics: the kinematics file", self.error(HEADER + "a,calc.stl,talus.stl,right,c.csv,no.csv,\n"))
        self.assertIn(":2: scene: the scene", self.error(HEADER + "a,,,right,,,no.toml\n"))
        self.assertIn(":2: fixed: 'calc.txt': expected a mesh", self.error(HEADER + "a,calc.txt,talus.stl,right,,,\n"))
        self.assertIn("label 'x' of", self.error(HEADER + "a,labels.nii.gz:x,talus.stl,right,,,\n"))
        self.assertIn("label '0' of", self.error(HEADER + "a,labels.nii.gz:0,talus.stl,right,,,\n"))
        self.assertIn("${DATA} is not set", self.error(HEADER + "a,${DATA}/calc.stl,talus.stl,right,,,\n"))
        rows = manifest.read_manifest(self.write(HEADER + "a,${D}/calc.stl,talus.stl,right,,,\n"), environ={"D": self.dir})
        self.assertEqual(rows["a"]["fixed"], os.path.join(self.dir, "calc.stl"))

    def test_columns_sides_pairs(self):
        self.assertIn("manifest.csv:1: columns: unknown column 'colour'", self.error("subject,side,colour\n"))
        self.assertIn("manifest.csv:1: columns: side appears twice", self.error("subject,side,side\n"))
        self.assertIn("manifest.csv:1: columns: no side column", self.error("subject,scene\na,s.toml\n"))
        self.assertIn(":2: side: expected right or left, got 'up'", self.error(HEADER + "a,,,up,,,s.toml\n"))
        self.assertIn(":2: columns: 3 fields, but the header has 7", self.error(HEADER + "a,,right\n"))
        self.assertIn(":2: fixed: give both bone files", self.error(HEADER + "a,,talus.stl,right,,,\n"))
        self.assertIn(":2: moving_kinematics: give both kinematics files", self.error(HEADER + "a,calc.stl,talus.stl,right,c.csv,,\n"))
        self.assertIn("manifest.csv:1: subject: no subjects", self.error(HEADER))
        self.assertIn("manifest.csv:1: columns: no header", self.error(""))

    def test_bytes(self):
        rows = manifest.read_manifest(self.write(("\ufeff" + HEADER + "a,,,right,,,s.toml\n").encode("utf-8"), "wb"), environ={})
        self.assertEqual(list(rows), ["a"])  # a byte order mark is allowed
        self.assertIn("manifest.csv:2: file: holds a NUL byte", self.error((HEADER + "a\0,,,right,,,s.toml\n").encode(), mode="wb"))
        self.assertIn("file: not UTF-8", self.error(HEADER.encode() + b"\xff\xfe,,,right,,,s.toml\n", mode="wb"))
        with self.assertRaises(manifest.ManifestError) as caught:
            manifest.read_manifest(os.path.join(self.dir, "none.csv"), environ={})
        self.assertIn("none.csv: file: no such file", str(caught.exception))

    def test_config(self):
        good = {"rom_grid": ["yaw=-10:10:1", "roll=-5:5:1"], "rom_threshold": 0.5, "threads": 2}
        self.assertEqual(manifest.check_config(good)["rom_threshold"], 0.5)
        for key, value, fragment in (("rom_threshold", float("nan"), "rom_threshold: expected a finite number in (0, 1]"),
                                     ("rom_threshold", ".nan", "rom_threshold"), ("rom_threshold", 0, "rom_threshold"),
                                     ("rom_threshold", 1.5, "rom_threshold"), ("rom_threshold", True, "rom_threshold"),
                                     ("threads", -5, "threads: expected a whole number 1 to 256"),
                                     ("threads", 2.5, "threads"), ("rom_grid", ["yaw=-10:10:1"], "rom_grid: expected two"),
                                     ("rom_grid", ["yaw=-10:nan:1", "roll=-5:5:1"], "finite numbers"),
                                     ("rom_grid", ["yaw=-10:10:0", "roll=-5:5:1"], "BY is 0"),
                                     ("rom_grid", ["vertical=-1:1:1", "roll=-5:5:1"], "DOF one of")):
            bad = dict(good)
            bad[key] = value
            with self.assertRaises(manifest.ManifestError) as caught:
                manifest.check_config(bad)
            self.assertIn(fragment, str(caught.exception))
            self.assertTrue(str(caught.exception).startswith("config: "))


if __name__ == "__main__":
    unittest.main()
