#!/usr/bin/env python3
"""test_rib2bpt.py - scripts/rib2bpt.py: patch order, meshes, transforms, refusals.

Run by meson as models_rib2bpt. Python 3 stdlib only.
"""

import os
import sys
import unittest

sys.dont_write_bytecode = True  # no __pycache__ in the source tree
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import converter_test  # noqa: E402
from converter_test import close  # noqa: E402
import rib2bpt  # noqa: E402

# point (u, v) of the test patch is (u, v, 10 u + v): u fastest in the RIB
P16 = " ".join("%d %d %d" % (u, v, 10 * u + v) for v in range(4) for u in range(4))
PATCH = 'Patch "bicubic" "P" [%s]\n' % P16


def parse(text, **kw):
    return converter_test.parse_text(rib2bpt, ".rib", text, **kw)[0]


class Reading(unittest.TestCase):
    def test_patch_rows_are_u(self):
        (p,) = parse(PATCH)
        for u in range(4):
            for v in range(4):
                self.assertEqual(p[4 * u + v], (u, v, 10 * u + v))

    def test_patch_mesh(self):
        # 7 x 4 mesh = 2 patches along u sharing the column u = 3
        pts = " ".join("%d %d 0" % (u, v) for v in range(4) for u in range(7))
        ps = parse('Basis "bezier" 3 "bezier" 3\nPatchMesh "bicubic" 7 "nonperiodic" 4 '
                   '"nonperiodic" "P" [%s]\n' % pts)
        self.assertEqual(len(ps), 2)
        self.assertEqual(ps[0][0], (0, 0, 0))
        self.assertEqual(ps[0][15], (3, 3, 0))
        self.assertEqual(ps[1][0], (3, 0, 0))
        self.assertEqual(ps[1][4 * 1 + 2], (4, 2, 0))

    def test_last_transform_applies_first(self):
        (p,) = parse("Translate 1 0 0\nScale 2 2 2\n" + PATCH)
        self.assertTrue(close(p[4], (3, 0, 20)))       # (1,0,10) -> (2,0,20) -> (3,0,20)
        (p,) = parse("Scale 2 2 2\nTranslate 1 0 0\n" + PATCH)
        self.assertTrue(close(p[4], (4, 0, 20)))

    def test_rotate(self):
        (p,) = parse("Rotate 90 0 0 1\n" + PATCH)
        self.assertTrue(close(p[4], (0, 1, 10)))       # x towards y

    def test_concat_transform_row_vectors(self):
        (p,) = parse("ConcatTransform [1 0 0 0  0 1 0 0  0 0 1 0  5 6 7 1]\n" + PATCH)
        self.assertTrue(close(p[0], (5, 6, 7)))

    def test_scopes(self):
        ps = parse("TransformBegin\nTranslate 0 0 100\n" + PATCH + "TransformEnd\n"
                   "AttributeBegin\nColor [1 0 0]\nSurface \"plastic\" \"Ks\" [0.5]\n"
                   + PATCH + "AttributeEnd\n")
        self.assertEqual(ps[0][0], (0, 0, 100))
        self.assertEqual(ps[1][0], (0, 0, 0))

    def test_world_begin_resets(self):
        (p,) = parse("Projection \"perspective\" \"fov\" [40]\nTranslate 0 0 5\nWorldBegin\n"
                     + PATCH + "WorldEnd\n")
        self.assertEqual(p[0], (0, 0, 0))

    def test_ignore_shapes(self):
        notes = []
        ps = parse("Sphere 1 -1 1 360\n# a comment\n" + PATCH, ignore_shapes=True,
                   warn=notes.append)
        self.assertEqual(len(ps), 1)
        self.assertIn("Sphere", notes[0])


class Refusals(unittest.TestCase):
    def refused(self, text, line, what, **kw):
        with self.assertRaises(rib2bpt.RibError) as cm:
            parse(text, **kw)
        self.assertIn(".rib:%d: " % line, str(cm.exception))
        self.assertIn(what, str(cm.exception))

    def test_refusals(self):
        self.refused("\nSphere 1 -1 1 360\n", 2, "not a bicubic Bezier patch")
        self.refused('Basis "bspline" 1 "bspline" 1\n' + PATCH, 2, "basis other than")
        self.refused('Patch "bicubic" "Pw" [%s]\n' % P16, 1, '"Pw" points')
        self.refused('Patch "bilinear" "P" [0 0 0 1 0 0 0 1 0 1 1 0]\n', 1, "bilinear")
        self.refused('Patch "bicubic" "P" [1 2 3]\n', 1, "needs 16 points")
        self.refused('PatchMesh "bicubic" 5 "nonperiodic" 4 "nonperiodic" "P" [0]\n', 1,
                     "not 3 n + 1")
        self.refused('PatchMesh "bicubic" 4 "periodic" 4 "nonperiodic" "P" [0]\n', 1,
                     "nonperiodic")
        self.refused("AttributeBegin\n" + PATCH, 1, "AttributeBegin is not closed")
        self.refused("TransformBegin\nAttributeEnd\n", 2, "without its AttributeBegin")
        self.refused("Scale 1 0 1\n", 1, "Scale by zero")
        self.refused("Translate 1 2\nWorldBegin\n", 1, "Translate needs 3 numbers")
        self.refused('ReadArchive "x.rib"\n', 1, "not supported")
        self.refused("Translate 2e6 0 0\n" + PATCH, 2, "out of range")
        self.refused("WorldBegin\nWorldEnd\n", 3, "no bicubic patch")
        self.refused("\x01\x02", 1, "binary")
        self.refused('Patch "bicubic" "P" [%s\n' % P16, 1, "unterminated")

    def test_cli(self):
        converter_test.check_cli(self, "rib2bpt", ".rib", "WorldBegin\nTorus 1 0.2 0 360 360\n",
                                 "rib2bpt: %s:2: Torus", "Translate 0 0 3\n" + PATCH)


if __name__ == "__main__":
    unittest.main(verbosity=2)
