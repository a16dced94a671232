#!/usr/bin/env python3
"""test_pov2bpt.py - scripts/pov2bpt.py: transforms, axes, instancing, refusals.

Run by meson as models_pov2bpt (PL_CLI: the patchline binary, to check that
the output is read back). Python 3 stdlib only.
"""

import io
import os
import sys
import unittest

sys.dont_write_bytecode = True  # no __pycache__ in the source tree
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import converter_test  # noqa: E402
from converter_test import close  # noqa: E402
import pov2bpt  # noqa: E402

GRID = "\n".join(" ".join("<%d, %d, 0>" % (i, j) for i in range(4)) for j in range(4))


def patch_src(mods=""):
    return "bicubic_patch { type 1 flatness 0 u_steps 3 v_steps 3\n%s\n%s }\n" % (GRID, mods)


def parse(text, **kw):
    return converter_test.parse_text(pov2bpt, ".pov", text, **kw)


class Transforms(unittest.TestCase):
    def one(self, mods):
        (patches, _) = parse(patch_src(mods))
        self.assertEqual(len(patches), 1)
        return patches[0].world_points()

    def test_points_in_order(self):
        pts = self.one("")
        self.assertEqual(pts[0], (0.0, 0.0, 0.0))
        self.assertEqual(pts[1], (1.0, 0.0, 0.0))
        self.assertEqual(pts[4], (0.0, 1.0, 0.0))
        self.assertEqual(pts[15], (3.0, 3.0, 0.0))

    def test_rotate_left_handed(self):
        # POV-Ray: +90 about x takes y to z, about y takes z to x, about z takes x to y
        self.assertTrue(close(self.one("rotate 90*x")[4], (0, 0, 1)))
        self.assertTrue(close(pov2bpt.mat_apply(pov2bpt.transform_matrix("rotate", (0, 90, 0)),
                                                (0, 0, 1)), (1, 0, 0)))
        self.assertTrue(close(self.one("rotate <0, 0, 90>")[1], (0, 1, 0)))

    def test_rotate_x_then_y_then_z(self):
        # <90, 90, 0>: y -> z (about x), then z -> x (about y)
        self.assertTrue(close(self.one("rotate <90, 90, 0>")[4], (1, 0, 0)))

    def test_order_of_modifiers(self):
        self.assertTrue(close(self.one("scale 2 translate <1, 0, 0>")[1], (3, 0, 0)))
        self.assertTrue(close(self.one("translate <1, 0, 0> scale 2")[1], (4, 0, 0)))
        self.assertTrue(close(self.one("scale <1, -1, 1>")[4], (0, -1, 0)))
        self.assertTrue(close(self.one("matrix <1,0,0, 0,1,0, 0,0,1, 5,6,7>")[0], (5, 6, 7)))

    def test_expressions_and_declares(self):
        (patches, _) = parse("#declare D = -2*(1+0.5);\n#declare V = <1, 2, 3>;\n"
                             + patch_src("translate V + D*z"))
        self.assertTrue(close(patches[0].world_points()[0], (1, 2, 0)))

    def test_union_object_instancing(self):
        src = ("#declare P = " + patch_src() + "#declare U = union { object { P } "
               "object { P scale <-1, 1, 1> } translate 10*y }\n"
               "object { U rotate 0*x }\n")
        (patches, _) = parse(src)
        self.assertEqual(len(patches), 2)
        self.assertTrue(close(patches[0].world_points()[1], (1, 10, 0)))
        self.assertTrue(close(patches[1].world_points()[1], (-1, 10, 0)))
        # the chain is kept innermost first, for a reference that replays it
        self.assertEqual([k for k, _ in patches[1].transforms], ["scale", "translate", "rotate"])

    def test_select_object(self):
        src = "#declare A = " + patch_src() + patch_src() + patch_src()
        (patches, _) = parse(src, want="A")
        self.assertEqual(len(patches), 1)
        (patches, _) = parse(src)
        self.assertEqual(len(patches), 2)

    def test_skipped_statements(self):
        src = ("#version 3.7;\nglobal_settings { assumed_gamma 1.0 }\n#include \"colors.inc\"\n"
               "#default { finish { ambient 0.1 } }\n#declare C = color rgb <1, 0, 0>;\n"
               "#declare T = texture { pigment { C } }\ncamera { location <0, 0, -5> }\n"
               "/* a /* nested */ comment */ // and a line comment\n"
               + patch_src("texture { T } no_shadow hollow on uv_mapping"))
        (patches, _) = parse(src)
        self.assertEqual(len(patches), 1)

    def test_ignore_shapes(self):
        src = "sphere { 0, 1 }\n" + "union { torus { 1, 0.1 } " + patch_src() + "}\n"
        notes = []
        (patches, _) = parse(src, ignore_shapes=True, warn=notes.append)
        self.assertEqual(len(patches), 1)
        self.assertEqual(len(notes), 2)
        self.assertIn("sphere", notes[0])


class Axes(unittest.TestCase):
    def test_reflection(self):
        self.assertEqual(pov2bpt.patchline_from_pov((1, 2, 3)), (1, 3, 2))
        self.assertEqual(pov2bpt.pov_from_patchline(pov2bpt.patchline_from_pov((1, 2, 3))),
                         (1, 2, 3))

    def test_bpt_layout(self):
        (patches, _) = parse(patch_src("translate <0, 0, 5>"))
        out = io.StringIO()
        pov2bpt.write_bpt(patches, out)
        lines = out.getvalue().splitlines()
        self.assertEqual(lines[0], "1")
        self.assertEqual(lines[1], "3 3")
        self.assertEqual(len(lines), 18)
        # row 0 of the file is the first row of the bicubic_patch; POV z -> patchline y
        self.assertEqual([float(c) for c in lines[3].split()], [1.0, 5.0, 0.0])


class Refusals(unittest.TestCase):
    def refused(self, text, where, what, **kw):
        with self.assertRaises(pov2bpt.PovError) as cm:
            parse(text, **kw)
        msg = str(cm.exception)
        self.assertIn(".pov:%d: " % where, msg)
        self.assertIn(what, msg)

    def test_refusals(self):
        self.refused("\n\nsphere { 0, 1 }\n", 3, "not a bicubic patch")
        self.refused("merge { }\n", 1, "not a bicubic patch", ignore_shapes=True)
        self.refused("#if (1)\n#end\n", 1, "#if is not supported")
        self.refused("\n" + patch_src("translate Q"), 7, "'Q' is not declared")
        self.refused(patch_src().replace("<3, 3, 0>", ""), 6, "needs 16 control points, found 15")
        self.refused(patch_src("matrix <1, 2, 3>"), 6, "matrix needs 12 numbers")
        self.refused(patch_src("scale <1, 0, 1>"), 6, "scale by zero")
        self.refused(patch_src("translate 2e6*x"), 6, "out of range")
        self.refused(patch_src("scale 1e5 scale 100"), 1, "out of range")
        self.refused(patch_src("bounded_by { box { 0, 1 } }"), 6, "unsupported here")
        self.refused("bicubic_patch {\n" + GRID + "\n", 1, "unterminated")
        self.refused("/* open\n", 1, "unterminated /* comment")
        self.refused("camera { }\n", 2, "no bicubic_patch found")
        self.refused(patch_src(), 7, "no object 'A'", want="A")
        self.refused(patch_src("translate <1, 2>"), 6, "needs a 3-vector")
        self.refused(patch_src("translate 1/0"), 6, "division by zero")
        self.refused("\x01", 1, "unexpected character")
        # instancing that doubles at each level is refused before it is built
        src = "#declare A0 = " + patch_src()
        for k in range(1, 20):
            src += "#declare A%d = union { object { A%d } object { A%d } }\n" % (k, k - 1, k - 1)
        self.refused(src + "object { A19 }\n", 24, "more than 200000 patches")
        self.refused(patch_src("translate " + "(" * 3000 + "1" + ")" * 3000), 6,
                     "nesting too deep")

    def test_cli(self):
        converter_test.check_cli(self, "pov2bpt", ".pov", "\ntorus { 1, 0.2 }\n", "pov2bpt: %s:2: 'torus'",
                                 patch_src("rotate -30*x translate <0, 0, 4>"))


if __name__ == "__main__":
    unittest.main(verbosity=2)
