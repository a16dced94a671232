#!/usr/bin/env python3
"""rib2bpt.py - RenderMan RIB bicubic Bezier patches -> patchline .bpt (Python 3, stdlib only).

    scripts/rib2bpt.py SCENE.rib [-o OUT.bpt] [--ignore-shapes]

What is read (a strict subset of RIB, ASCII only):
- Patch "bicubic" "P" [48 numbers] (further parameter lists are skipped);
- PatchMesh "bicubic" nu "nonperiodic" nv "nonperiodic" "P" [...], with
  nu = 3 m + 1 and nv = 3 n + 1 under the Bezier basis (m x n patches);
- Basis "bezier" 3 "bezier" 3 (the default); any other basis is refused;
- Translate, Rotate, Scale, ConcatTransform, Transform, Identity, and their
  scopes TransformBegin/End and AttributeBegin/End. As in the RenderMan
  Interface, each transform is concatenated so that the one given last is
  applied to the points first. WorldBegin resets the transform (what comes
  before it is the camera's);
- everything else that is not geometry (Attribute, Color, Surface, Option,
  Display, Projection, ...) is skipped with its arguments.
Other geometry (NuPatch, Sphere, polygons, subdivision meshes, ...), a
periodic PatchMesh, "Pw" or "Pz" points, a bilinear patch, ReadArchive,
binary RIB, unbalanced scopes and files over 16 MiB are refused with
FILE:LINE. With
--ignore-shapes other geometry is skipped instead, each named on stderr.

Coordinates are copied as they are. RenderMan's space is left-handed and
patchline's right-handed, so patchline draws the mirror image of what a
RenderMan renderer would show from the same place; a silhouette comparison of
the converted file with itself is unaffected.

Patch order. RIB lists a patch's points with u varying fastest; the .bpt's
rows are u (patchline index i = u, j = v), so point (u, v) of the RIB is
written as row u, column v.
"""

import argparse
import math
import os
import re
import sys

sys.dont_write_bytecode = True  # no __pycache__ in the source tree
import bptconv  # noqa: E402 (beside this script)

_TOKEN = re.compile(r"""
    (?P<ws>[ \t\r\f\v]+) |
    (?P<nl>\n) |
    (?P<comment>\#[^\n]*) |
    (?P<str>"[^"\n]*") |
    (?P<num>[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?) |
    (?P<open>\[) |
    (?P<close>\]) |
    (?P<id>[A-Za-z_][A-Za-z_0-9]*)
""", re.VERBOSE)

_GEOMETRY = {"Polygon", "GeneralPolygon", "PointsPolygons", "PointsGeneralPolygons",
             "NuPatch", "TrimCurve", "SubdivisionMesh", "HierarchicalSubdivisionMesh",
             "Sphere", "Cone", "Cylinder", "Hyperboloid", "Paraboloid", "Disk", "Torus",
             "Points", "Curves", "Blobby", "Procedural", "Geometry", "Volume",
             "ObjectInstance", "SolidBegin", "MotionBegin"}


class RibError(Exception):
    def __init__(self, fname, line, msg):
        super().__init__("%s:%d: %s" % (fname, line, msg))


def tokenize(text, fname):
    toks, pos, line, n = [], 0, 1, len(text)
    while pos < n:
        m = _TOKEN.match(text, pos)
        if not m:
            raise RibError(fname, line, "unexpected character %r (binary RIB is not read)"
                           % text[pos])
        kind = m.lastgroup
        if kind == "nl":
            line += 1
        elif kind not in ("ws", "comment"):
            v = m.group(kind)
            if kind == "num":
                v = float(v)
            elif kind == "str":
                v = v[1:-1]
            toks.append((kind, v, line))
        pos = m.end()
    toks.append(("eof", None, line))
    return toks


# 4x4 matrices, column vectors: p' = M p
def mat_mul(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(4)) for j in range(4)] for i in range(4)]


def mat_identity():
    return [[1.0 if i == j else 0.0 for j in range(4)] for i in range(4)]


def mat_apply(m, p):
    return tuple(m[i][0] * p[0] + m[i][1] * p[1] + m[i][2] * p[2] + m[i][3] for i in range(3))


def rotation(angle, axis):
    """Rotation by angle degrees about axis (Rodrigues' formula: x towards y for
    a positive angle about z)."""
    ln = math.sqrt(sum(c * c for c in axis))
    x, y, z = (c / ln for c in axis)
    a = math.radians(angle)
    c, s, t = math.cos(a), math.sin(a), 1.0 - math.cos(a)
    return [[t * x * x + c, t * x * y - s * z, t * x * z + s * y, 0.0],
            [t * x * y + s * z, t * y * y + c, t * y * z - s * x, 0.0],
            [t * x * z - s * y, t * y * z + s * x, t * z * z + c, 0.0],
            [0.0, 0.0, 0.0, 1.0]]


class Parser:
    def __init__(self, text, fname, ignore_shapes=False, warn=None):
        self.t = tokenize(text, fname)
        self.k = 0
        self.fname = fname
        self.ignore_shapes = ignore_shapes
        self.warn = warn or (lambda m: None)
        self.ctm = mat_identity()
        self.stack = []
        self.basis_ok = True
        self.patches = []

    def fail(self, msg, tok=None):
        raise RibError(self.fname, (tok or self.t[self.k])[2], msg)

    def next(self):
        tok = self.t[self.k]
        if tok[0] != "eof":
            self.k += 1
        return tok

    def numbers(self, count, what):
        """count plain numbers, or one [array] of count numbers."""
        tok = self.t[self.k]
        if tok[0] == "open":
            vals = self.array()
        else:
            vals = []
            while len(vals) < count and self.t[self.k][0] == "num":
                vals.append(self.next()[1])
        if len(vals) != count:
            self.fail("%s needs %d numbers, found %d" % (what, count, len(vals)), tok)
        return vals

    def array(self):
        start = self.next()
        if start[0] != "open":
            self.fail("expected '['", start)
        vals = []
        while True:
            tok = self.next()
            if tok[0] == "close":
                return vals
            if tok[0] == "eof":
                self.fail("unterminated '[' opened here", start)
            vals.append(tok[1])

    def skip_args(self):
        while self.t[self.k][0] in ("num", "str", "open"):
            if self.t[self.k][0] == "open":
                self.array()
            else:
                self.next()

    def params(self, req):
        """The parameter list: returns the 'P' array and its token."""
        p, ptok = None, None
        while self.t[self.k][0] == "str":
            name = self.next()
            words = name[1].split()
            base = words[-1] if words else ""
            val_tok = self.t[self.k]
            if val_tok[0] == "open":
                vals = self.array()
            elif val_tok[0] in ("num", "str"):
                vals = [self.next()[1]]
            else:
                self.fail("parameter \"%s\" has no value" % name[1], name)
            if base in ("Pw", "Pz"):
                self.fail("%s with \"%s\" points is not converted (only \"P\")" % (req[1], base),
                          name)
            if base == "P":
                p, ptok = vals, val_tok
        if p is None:
            self.fail("%s without \"P\"" % req[1], req)
        if not all(isinstance(v, float) for v in p):
            self.fail("\"P\" must hold numbers", ptok)
        return p, ptok

    def add_patch(self, pts, tok):
        # pts[u + 4 v] -> rows u
        rows = []
        for u in range(4):
            for v in range(4):
                q = mat_apply(self.ctm, pts[u + 4 * v])
                if not all(math.isfinite(c) and abs(c) <= 1e6 for c in q):
                    self.fail("a transformed control point is out of range (|coordinate| "
                              "<= 10^6)", tok)
                rows.append(q)
        self.patches.append(rows)

    def concat(self, m):
        self.ctm = mat_mul(self.ctm, m)

    def request(self):
        tok = self.next()
        if tok[0] != "id":
            self.fail("expected a request, found %r" % (tok[1],), tok)
        r = tok[1]
        if r in ("AttributeBegin", "TransformBegin"):
            self.stack.append((r, self.ctm, self.basis_ok, tok))
        elif r in ("AttributeEnd", "TransformEnd"):
            want = r.replace("End", "Begin")
            if not self.stack or self.stack[-1][0] != want:
                self.fail("%s without its %s" % (r, want), tok)
            _, self.ctm, basis, _ = self.stack.pop()
            if r == "AttributeEnd":
                self.basis_ok = basis
        elif r == "WorldBegin":
            self.ctm = mat_identity()
        elif r == "Identity":
            self.ctm = mat_identity()
        elif r == "Translate":
            x, y, z = self.numbers(3, r)
            self.concat([[1, 0, 0, x], [0, 1, 0, y], [0, 0, 1, z], [0, 0, 0, 1]])
        elif r == "Scale":
            x, y, z = self.numbers(3, r)
            if x == 0 or y == 0 or z == 0:
                self.fail("Scale by zero", tok)
            self.concat([[x, 0, 0, 0], [0, y, 0, 0], [0, 0, z, 0], [0, 0, 0, 1]])
        elif r == "Rotate":
            a, x, y, z = self.numbers(4, r)
            if x == 0 and y == 0 and z == 0:
                self.fail("Rotate about a zero axis", tok)
            self.concat(rotation(a, (x, y, z)))
        elif r in ("ConcatTransform", "Transform"):
            v = self.numbers(16, r)
            # RIB matrices are row-vector form: p' = p M; transpose to column form
            m = [[v[4 * j + i] for j in range(4)] for i in range(4)]
            if m[3] != [0.0, 0.0, 0.0, 1.0]:
                self.fail("%s with a projective part is not converted" % r, tok)
            if r == "Transform":
                self.ctm = m
            else:
                self.concat(m)
        elif r == "Basis":
            args = []
            while self.t[self.k][0] in ("num", "str", "open"):
                args.append(self.array() if self.t[self.k][0] == "open" else self.next()[1])
            self.basis_ok = (len(args) == 4 and args[0] == "bezier" and args[1] == 3.0
                             and args[2] == "bezier" and args[3] == 3.0)
        elif r == "Patch":
            typ = self.next()
            if typ[0] != "str" or typ[1] not in ("bicubic", "bilinear"):
                self.fail("Patch needs \"bicubic\" or \"bilinear\"", typ)
            if typ[1] != "bicubic":
                self.fail("bilinear patches are not converted", typ)
            if not self.basis_ok:
                self.fail("a bicubic patch under a basis other than \"bezier\" 3 "
                          "\"bezier\" 3 is not converted", tok)
            p, ptok = self.params(tok)
            if len(p) != 48:
                self.fail("Patch \"bicubic\" needs 16 points (48 numbers), found %d numbers"
                          % len(p), ptok)
            self.add_patch([tuple(p[3 * i:3 * i + 3]) for i in range(16)], tok)
        elif r == "PatchMesh":
            typ = self.next()
            if typ[0] != "str" or typ[1] != "bicubic":
                self.fail("only PatchMesh \"bicubic\" is converted", typ)
            if not self.basis_ok:
                self.fail("a bicubic patch mesh under a basis other than \"bezier\" 3 "
                          "\"bezier\" 3 is not converted", tok)
            nu, uw, nv, vw = self.next(), self.next(), self.next(), self.next()
            if nu[0] != "num" or nv[0] != "num" or uw[1] != "nonperiodic" or vw[1] != "nonperiodic":
                self.fail("PatchMesh needs nu \"nonperiodic\" nv \"nonperiodic\"", tok)
            nu_i, nv_i = int(nu[1]), int(nv[1])
            if nu_i != nu[1] or nv_i != nv[1] or nu_i < 4 or nv_i < 4 or (nu_i - 1) % 3 or \
                    (nv_i - 1) % 3:
                self.fail("PatchMesh sizes %g x %g are not 3 n + 1 (Bezier, step 3)"
                          % (nu[1], nv[1]), nu)
            p, ptok = self.params(tok)
            if len(p) != 3 * nu_i * nv_i:
                self.fail("PatchMesh %d x %d needs %d numbers, found %d"
                          % (nu_i, nv_i, 3 * nu_i * nv_i, len(p)), ptok)
            pts = [tuple(p[3 * i:3 * i + 3]) for i in range(nu_i * nv_i)]
            for b in range((nv_i - 1) // 3):
                for a in range((nu_i - 1) // 3):
                    self.add_patch([pts[(3 * a + i) + nu_i * (3 * b + j)]
                                    for j in range(4) for i in range(4)], tok)
        elif r in _GEOMETRY:
            if not self.ignore_shapes:
                self.fail("%s is not a bicubic Bezier patch (--ignore-shapes skips it)" % r, tok)
            self.warn("%s:%d: ignored: %s" % (self.fname, tok[2], r))
            self.skip_args()
        elif r in ("ReadArchive", "ArchiveBegin", "ObjectBegin"):
            self.fail("%s is not supported" % r, tok)
        else:
            self.skip_args()

    def file(self):
        while self.t[self.k][0] != "eof":
            self.request()
        if self.stack:
            self.fail("%s is not closed" % self.stack[-1][0], self.stack[-1][3])
        if not self.patches:
            self.fail("no bicubic patch found")
        return self.patches


def parse_file(path, ignore_shapes=False, warn=None):
    """The patches (16 points, rows u) of a RIB file; raises RibError or OSError."""
    if os.path.getsize(path) > 16 << 20:
        raise RibError(path, 1, "file larger than 16 MiB")
    with open(path, "rb") as f:
        raw = f.read()
    try:
        text = raw.decode("ascii")
    except UnicodeDecodeError:
        raise RibError(path, raw[:raw.find(b"\n") + 1].count(b"\n") + 1,
                       "not an ASCII RIB (binary RIB is not read)")
    return Parser(text, path, ignore_shapes, warn).file()


write_bpt = bptconv.write_bpt


def main(argv=None):
    ap = argparse.ArgumentParser(description="RIB bicubic Bezier patches -> patchline .bpt")
    ap.add_argument("scene")
    ap.add_argument("-o", "--output", help="output .bpt (default: stdout)")
    ap.add_argument("--ignore-shapes", action="store_true",
                    help="skip other geometry instead of refusing it")
    a = ap.parse_args(argv)
    def convert():
        return parse_file(a.scene, a.ignore_shapes, lambda m: print("rib2bpt: " + m, file=sys.stderr))
    return bptconv.run("rib2bpt", a.output, convert, (RibError, OSError))


if __name__ == "__main__":
    sys.exit(main())
