#!/usr/bin/env python3
"""pov2bpt.py - POV-Ray bicubic_patch objects -> patchline .bpt (Python 3, stdlib only).

    scripts/pov2bpt.py SCENE.pov [-o OUT.bpt] [--object NAME] [--define NAME=VALUE]...
                       [--ignore-shapes]

What is read (a small, strict subset of the POV-Ray 3.7 scene language):
- bicubic_patch { [type N] [flatness F] [u_steps N] [v_steps N]
  [uv_vectors <a,b> <c,d> <e,f> <g,h>] 16 control points [modifiers] };
- union { OBJECT... [modifiers] } and object { NAME [modifiers] };
- modifiers: translate V, rotate V, scale V, matrix <12 numbers> (applied in
  order, as POV-Ray applies them), texture/pigment/finish/normal/interior/
  material { ... } (skipped), and the flags no_shadow, no_image, no_reflection,
  hollow, double_illuminate, uv_mapping, inverse (ignored);
- #declare / #local NAME = a float or vector expression (numbers, <x,y,z>,
  x, y, z, + - * /, parentheses, declared names) or an object; a declared
  texture, pigment, finish, colour or other shape is skipped;
- #version, #default { ... } (skipped) and #include "..." (not read: textures from includes are skipped
  with the blocks that use them); camera, light_source, global_settings,
  background, sky_sphere, fog, media, photons, radiosity at the top level
  (skipped).
At most 200,000 patches (after instancing) and 16 MiB of file are read.
Everything else (other directives such as #if or #while, macros, functions,
other shapes, CSG other than union) is refused with FILE:LINE. With
--ignore-shapes other shapes (sphere, torus, blob, ...) are skipped instead,
each named on stderr; merge is not accepted either way.

Without --object the converter takes every bicubic_patch, union and object at
the top level of the file; with --object NAME only the declared object NAME.
An identifier the file uses without declaring it (a scene file's setting for
an include file, say) can be given with --define NAME=VALUE.

Coordinates. POV-Ray is left-handed (x right, y up, z into the screen);
patchline is right-handed, and takes every .bpt as z up. The converter maps
POV-Ray (x, y, z) to patchline (x, z, y): a reflection, so the handedness
changes, and patchline's default view of a z-up model (looking along +y, z
up, x to the right) is POV-Ray's usual view (looking along +z, y up, x to
the right). The mapping is its own inverse (pov_from_patchline).

Patch order. A bicubic_patch lists its 16 points in 4 rows of 4; the rows
are written as the .bpt's rows (index i = u in patchline). Which parameter
POV-Ray calls u does not change the surface.

As a module (tests/models_iou.py): parse_file() returns Patch records with
the control points before transformation and the transform chain, so that a
reference scene can let POV-Ray apply the transforms itself.
"""

import argparse
import math
import os
import re
import sys

sys.dont_write_bytecode = True  # no __pycache__ in the source tree
import bptconv  # noqa: E402 (beside this script)


MAX_PATCHES = 200000      # refused beyond this (instancing can multiply them)
MAX_FILE_BYTES = 16 << 20


class PovError(Exception):
    """A refusal, with the file and line it is about."""

    def __init__(self, fname, line, msg):
        super().__init__("%s:%d: %s" % (fname, line, msg))


# ---- tokens ----

_TOKEN = re.compile(r"""
    (?P<ws>[ \t\r\f\v]+) |
    (?P<nl>\n) |
    (?P<lc>//[^\n]*) |
    (?P<bc>/\*) |
    (?P<num>(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?) |
    (?P<dir>\#[A-Za-z_]+) |
    (?P<id>[A-Za-z_][A-Za-z_0-9]*) |
    (?P<str>"[^"\n]*") |
    (?P<punct>[{}<>,()*/+\-;=\[\]!&|?:.])
""", re.VERBOSE)


def tokenize(text, fname):
    """List of (kind, value, line). Block comments nest, as in POV-Ray."""
    toks = []
    pos, line, n = 0, 1, len(text)
    while pos < n:
        m = _TOKEN.match(text, pos)
        if not m:
            raise PovError(fname, line, "unexpected character %r" % text[pos])
        kind = m.lastgroup
        if kind == "nl":
            line += 1
        elif kind == "bc":
            depth, p = 1, m.end()
            start = line
            while depth and p < n:
                if text.startswith("/*", p):
                    depth, p = depth + 1, p + 2
                elif text.startswith("*/", p):
                    depth, p = depth - 1, p + 2
                else:
                    if text[p] == "\n":
                        line += 1
                    p += 1
            if depth:
                raise PovError(fname, start, "unterminated /* comment")
            pos = p
            continue
        elif kind not in ("ws", "lc"):
            toks.append((kind, m.group(kind), line))
        pos = m.end()
    toks.append(("eof", "", line))
    return toks


# ---- affine transforms, POV-Ray's convention: row vectors, p' = p M + t ----

def mat_identity():
    return [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [0.0, 0.0, 0.0]]


def mat_compose(a, b):
    """The transform 'a, then b' (both 4x3: 3 rows of M, then t)."""
    r = [[sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)] for i in range(3)]
    t = [sum(a[3][k] * b[k][j] for k in range(3)) + b[3][j] for j in range(3)]
    return r + [t]


def mat_apply(m, p):
    return tuple(p[0] * m[0][j] + p[1] * m[1][j] + p[2] * m[2][j] + m[3][j] for j in range(3))


def transform_matrix(kind, v):
    """The matrix of one POV-Ray transform. rotate <a,b,c> turns by a degrees
    about x, then b about y, then c about z; a positive angle turns y towards
    z, z towards x and x towards y (the left-hand rule in POV-Ray's axes)."""
    if kind == "translate":
        m = mat_identity()
        m[3] = list(v)
        return m
    if kind == "scale":
        if any(c == 0.0 for c in v):
            return None
        return [[v[0], 0.0, 0.0], [0.0, v[1], 0.0], [0.0, 0.0, v[2]], [0.0, 0.0, 0.0]]
    if kind == "matrix":
        return [list(v[0:3]), list(v[3:6]), list(v[6:9]), list(v[9:12])]
    # rotate
    m = mat_identity()
    for axis in range(3):
        a = math.radians(v[axis])
        c, s = math.cos(a), math.sin(a)
        r = mat_identity()
        i, j = [(1, 2), (2, 0), (0, 1)][axis]
        r[i][i], r[j][j] = c, c
        r[i][j], r[j][i] = s, -s
        m = mat_compose(m, r)
    return m


class Patch:
    """One bicubic_patch: points as written (POV-Ray axes, before any
    transform), the transforms applied to it innermost first, and where it is."""

    def __init__(self, points, line):
        self.points = points          # 16 (x, y, z) tuples, rows of 4; shared by copies
        self.transforms = []          # [(kind, values)], innermost first
        self.line = line

    def world_points(self):
        m = mat_identity()
        for kind, v in self.transforms:
            m = mat_compose(m, transform_matrix(kind, v))
        return [mat_apply(m, p) for p in self.points]


def patchline_from_pov(p):
    return (p[0], p[2], p[1])


pov_from_patchline = patchline_from_pov


# ---- parser ----

_SKIP_BLOCKS = {"texture", "pigment", "finish", "normal", "interior", "material",
                "interior_texture", "photons", "radiosity"}
_FLAGS = {"no_shadow", "no_image", "no_reflection", "hollow", "double_illuminate",
          "uv_mapping", "inverse"}
_TOP_SKIP = {"camera", "light_source", "global_settings", "background", "sky_sphere",
             "fog", "media", "photons", "radiosity", "rainbow"}
_SHAPES = {"blob", "box", "cone", "cubic", "cylinder", "disc", "height_field",
           "isosurface", "julia_fractal", "lathe", "lemon", "mesh", "mesh2", "ovus",
           "parametric", "plane", "poly", "polygon", "polynomial", "prism", "quadric",
           "quartic", "smooth_triangle", "sor", "sphere", "sphere_sweep",
           "superellipsoid", "text", "torus", "triangle", "difference",
           "intersection", "merge", "light_group", "isosurface"}


class Parser:
    def __init__(self, text, fname, defines=None, ignore_shapes=False, warn=None):
        self.t = tokenize(text, fname)
        self.k = 0
        self.fname = fname
        self.syms = {}
        self.ignore_shapes = ignore_shapes
        self.warn = warn or (lambda msg: None)
        for name, value in (defines or {}).items():
            sub = Parser(value, "--define %s" % name)
            self.syms[name] = ("value", sub.expr())
            if sub.peek()[0] != "eof":
                raise PovError(sub.fname, 1, "trailing text after the value")

    # token helpers
    def peek(self, off=0):
        return self.t[min(self.k + off, len(self.t) - 1)]

    def next(self):
        tok = self.t[self.k]
        if tok[0] != "eof":
            self.k += 1
        return tok

    def fail(self, msg, tok=None):
        raise PovError(self.fname, (tok or self.peek())[2], msg)

    def expect(self, value):
        tok = self.next()
        if tok[1] != value or tok[0] == "str":
            self.fail("expected '%s', found %s" % (value, self.show(tok)), tok)
        return tok

    @staticmethod
    def show(tok):
        return "end of file" if tok[0] == "eof" else "'%s'" % tok[1]

    def skip_block(self):
        """Skip a balanced { ... } (the opening brace is next)."""
        start = self.expect("{")
        depth = 1
        while depth:
            tok = self.next()
            if tok[0] == "eof":
                self.fail("unterminated block opened here", start)
            if tok[1] == "{" and tok[0] == "punct":
                depth += 1
            elif tok[1] == "}" and tok[0] == "punct":
                depth -= 1

    # expressions: floats and 3-vectors (a float is promoted where a vector is needed)
    def expr(self, in_vector=False):
        return self.left_assoc(("+", "-"), self.term, in_vector)

    def term(self, in_vector):
        return self.left_assoc(("*", "/"), self.factor, in_vector)

    def left_assoc(self, ops, operand, in_vector):
        """operand (op operand)* for the left-associative operators ops."""
        v = operand(in_vector)
        while self.peek()[1] in ops and self.peek()[0] == "punct":
            op = self.next()[1]
            w = operand(in_vector)
            v = self.arith(op, v, w)
        return v

    def arith(self, op, a, b):
        if isinstance(a, tuple) or isinstance(b, tuple):
            a = a if isinstance(a, tuple) else (a,) * 3
            b = b if isinstance(b, tuple) else (b,) * 3
            if op == "/" and any(c == 0.0 for c in b):
                self.fail("division by zero")
            return tuple({"+": x + y, "-": x - y, "*": x * y, "/": x / y if y else 0.0}[op]
                         for x, y in zip(a, b))
        if op == "/" and b == 0.0:
            self.fail("division by zero")
        return {"+": a + b, "-": a - b, "*": a * b, "/": a / b if b else 0.0}[op]

    def factor(self, in_vector):
        tok = self.next()
        kind, val = tok[0], tok[1]
        if kind == "num":
            return float(val)
        if kind == "punct" and val in ("-", "+"):
            v = self.factor(in_vector)
            if val == "+":
                return v
            return tuple(-c for c in v) if isinstance(v, tuple) else -v
        if kind == "punct" and val == "(":
            v = self.expr()
            self.expect(")")
            return v
        if kind == "punct" and val == "<":
            comps = [self.expr(in_vector=True)]
            while self.peek()[1] == "," and self.peek()[0] == "punct":
                self.next()
                comps.append(self.expr(in_vector=True))
            self.expect(">")
            if any(isinstance(c, tuple) for c in comps):
                self.fail("a vector inside a vector", tok)
            return tuple(comps)
        if kind == "id":
            if val in ("x", "y", "z"):
                return {"x": (1.0, 0.0, 0.0), "y": (0.0, 1.0, 0.0), "z": (0.0, 0.0, 1.0)}[val]
            if val == "pi":
                return math.pi
            sym = self.syms.get(val)
            if sym is None:
                self.fail("'%s' is not declared in this file (give it with --define %s=VALUE)"
                          % (val, val), tok)
            if sym[0] != "value":
                self.fail("'%s' is an object, not a number or vector" % val, tok)
            return sym[1]
        self.fail("expected a number or a vector, found %s" % self.show(tok), tok)

    def vector(self, what):
        tok = self.peek()
        v = self.expr()
        if not isinstance(v, tuple):
            v = (v,) * 3
        if len(v) != 3:
            self.fail("%s needs a 3-vector, found %d components" % (what, len(v)), tok)
        for c in v:
            if not math.isfinite(c) or abs(c) > 1e6:
                self.fail("%s: value %r out of range" % (what, c), tok)
        return v

    def number(self, what):
        tok = self.peek()
        v = self.expr()
        if isinstance(v, tuple):
            self.fail("%s needs a number, found a vector" % what, tok)
        return v

    # objects: a list of Patch
    def modifiers(self, patches, closing):
        """Parse modifiers up to the closing brace and apply the transforms."""
        while True:
            tok = self.peek()
            kind, val = tok[0], tok[1]
            if kind == "punct" and val == "}":
                self.next()
                return patches
            if kind == "id" and val in ("translate", "rotate", "scale"):
                self.next()
                v = self.vector(val)
                if val == "scale" and any(c == 0.0 for c in v):
                    self.fail("scale by zero", tok)
                for p in patches:
                    p.transforms.append((val, v))
            elif kind == "id" and val == "matrix":
                self.next()
                v = self.expr()
                if not isinstance(v, tuple) or len(v) != 12:
                    self.fail("matrix needs 12 numbers", tok)
                for p in patches:
                    p.transforms.append(("matrix", v))
            elif kind == "id" and val in _SKIP_BLOCKS:
                self.next()
                if self.peek()[1] == "{":
                    self.skip_block()
                # 'texture NAME' outside braces is not valid POV-Ray: refused below
                else:
                    self.fail("expected '{' after %s" % val)
            elif kind == "id" and val in _FLAGS:
                self.next()
                if self.peek()[0] == "id" and self.peek()[1] in ("on", "off", "true", "false",
                                                                 "yes", "no"):
                    self.next()
            elif kind == "eof":
                self.fail("unterminated %s block opened here" % closing[0], closing)
            else:
                return self.fail("%s: unsupported here in a %s (line %d)"
                                 % (self.show(tok), closing[1], closing[2]), tok)

    def check_count(self, n, tok):
        if n > MAX_PATCHES:
            self.fail("more than %d patches" % MAX_PATCHES, tok)

    def bicubic_patch(self, kw):
        self.expect("{")
        while self.peek()[0] == "id" and self.peek()[1] in ("type", "flatness", "u_steps",
                                                            "v_steps", "accuracy"):
            self.next()
            self.number("bicubic_patch setting")
        if self.peek()[0] == "id" and self.peek()[1] == "uv_vectors":
            self.next()
            for _ in range(4):
                self.expr()
        if self.peek()[1] == ",":
            self.next()
        pts = []
        for n in range(16):
            if n and self.peek()[1] == ",":
                self.next()
            tok = self.peek()
            if not (tok[0] == "punct" and tok[1] == "<") and tok[0] != "id":
                self.fail("bicubic_patch needs 16 control points, found %d and then %s"
                          % (n, self.show(tok)), tok)
            pts.append(self.vector("control point"))
        return self.modifiers([Patch(pts, kw[2])], (kw[0], "bicubic_patch", kw[2]))

    def union(self, kw):
        self.expect("{")
        patches = []
        while True:
            tok = self.peek()
            if tok[0] == "id" and (tok[1] in ("bicubic_patch", "union", "object")
                                   or tok[1] in _SHAPES):
                patches.extend(self.shape())
                self.check_count(len(patches), tok)
            elif tok[0] == "dir":
                self.directive(False)
            else:
                break
        return self.modifiers(patches, (kw[0], "union", kw[2]))

    def object_ref(self, kw):
        self.expect("{")
        tok = self.next()
        if tok[0] != "id":
            self.fail("object needs a declared name, found %s" % self.show(tok), tok)
        if tok[1] in ("bicubic_patch", "union", "object"):
            self.k -= 1
            inner = self.shape()
        else:
            sym = self.syms.get(tok[1])
            if sym is None:
                self.fail("object '%s' is not declared in this file" % tok[1], tok)
            if sym[0] == "other":
                if not self.ignore_shapes:
                    self.fail("object '%s' is not a bicubic patch (--ignore-shapes skips it)"
                              % tok[1], tok)
                self.warn("%s:%d: ignored: object %s" % (self.fname, tok[2], tok[1]))
                self.k -= 2
                self.next()
                self.skip_block()
                return []
            if sym[0] != "object":
                self.fail("'%s' is a value, not an object" % tok[1], tok)
            self.check_count(len(sym[1]), tok)
            inner = [copy_patch(p) for p in sym[1]]
        return self.modifiers(inner, (kw[0], "object", kw[2]))

    def shape(self):
        kw = self.next()
        if kw[1] == "bicubic_patch":
            return self.bicubic_patch(kw)
        if kw[1] == "union":
            return self.union(kw)
        if kw[1] == "object":
            return self.object_ref(kw)
        if kw[1] in _SHAPES:
            if not self.ignore_shapes or kw[1] in ("merge", "difference", "intersection"):
                self.fail("'%s' is not a bicubic patch (only bicubic_patch, union and object "
                          "are converted%s)" % (kw[1], "" if kw[1] in (
                              "merge", "difference", "intersection") else
                                                 "; --ignore-shapes skips other shapes"), kw)
            self.warn("%s:%d: ignored: %s" % (self.fname, kw[2], kw[1]))
            self.skip_block()
            return []
        self.fail("expected an object, found %s" % self.show(kw), kw)

    def directive(self, top):
        tok = self.next()
        d = tok[1]
        if d == "#version":
            self.number("#version")
            if self.peek()[1] == ";":
                self.next()
        elif d == "#include":
            s = self.next()
            if s[0] != "str":
                self.fail("#include needs a file name in quotes", s)
            self.warn("%s:%d: not read: #include %s" % (self.fname, tok[2], s[1]))
        elif d == "#default":
            self.skip_block()
        elif d in ("#declare", "#local"):
            name = self.next()
            if name[0] != "id" or name[1] in ("x", "y", "z"):
                self.fail("%s needs a name, found %s" % (d, self.show(name)), name)
            self.expect("=")
            nxt = self.peek()
            if nxt[0] == "id" and nxt[1] in ("bicubic_patch", "union", "object"):
                self.syms[name[1]] = ("object", self.shape())
            elif nxt[0] == "id" and (nxt[1] in _SKIP_BLOCKS or nxt[1] in _SHAPES):
                self.next()
                self.skip_block()
                self.syms[name[1]] = ("other", None)
            elif nxt[0] == "id" and nxt[1] in ("color", "colour", "rgb", "rgbf", "rgbt",
                                                "rgbft", "srgb"):
                while self.peek()[1] != ";" and self.peek()[0] not in ("eof", "dir"):
                    self.next()
                if self.peek()[1] != ";":
                    self.fail("a colour #declare needs a closing ';'")
                self.next()
                self.syms[name[1]] = ("other", None)
            elif nxt[0] == "id" and nxt[1] in self.syms and self.syms[nxt[1]][0] == "other":
                self.next()
                self.syms[name[1]] = ("other", None)
            else:
                self.syms[name[1]] = ("value", self.expr())
                if self.peek()[1] == ";":
                    self.next()
        else:
            self.fail("directive %s is not supported (only #declare, #local, #version, "
                      "#default, #include)" % d, tok)

    def file(self, want=None):
        """All top-level patches, or those of the declared object 'want'."""
        patches = []
        while True:
            tok = self.peek()
            if tok[0] == "eof":
                break
            if tok[0] == "dir":
                self.directive(True)
            elif tok[0] == "id" and tok[1] in _TOP_SKIP:
                self.next()
                self.skip_block()
            elif tok[0] == "id" and (tok[1] in ("bicubic_patch", "union", "object")
                                     or tok[1] in _SHAPES):
                if want is None:
                    patches.extend(self.shape())
                    self.check_count(len(patches), tok)
                else:
                    self.next()
                    self.skip_block()
            else:
                self.fail("unsupported statement %s" % self.show(tok))
        if want is not None:
            sym = self.syms.get(want)
            if sym is None or sym[0] != "object":
                raise PovError(self.fname, tok[2], "no object '%s' is declared in this file"
                               % want)
            patches = [copy_patch(p) for p in sym[1]]
        if not patches:
            raise PovError(self.fname, tok[2], "no bicubic_patch found")
        return patches


def copy_patch(p):
    q = Patch(p.points, p.line)
    q.transforms = list(p.transforms)
    return q


def parse_file(path, want=None, defines=None, ignore_shapes=False, warn=None):
    """The patches of a POV-Ray file (see the module comment); raises PovError
    or OSError. Refuses files over 16 MiB and more than MAX_PATCHES patches."""
    size = os.path.getsize(path)
    if size > MAX_FILE_BYTES:
        raise PovError(path, 1, "file larger than %d MiB" % (MAX_FILE_BYTES >> 20))
    with open(path, "rb") as f:
        raw = f.read()
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        text = raw.decode("latin-1")
    par = Parser(text, path, defines, ignore_shapes, warn)
    try:
        patches = par.file(want)
    except RecursionError:
        raise PovError(path, par.peek()[2], "nesting too deep")
    for p in patches:
        for q in p.world_points():
            if not all(math.isfinite(c) and abs(c) <= 1e6 for c in q):
                raise PovError(path, p.line, "a transformed control point is out of range "
                               "(|coordinate| <= 10^6)")
    return patches


def bpt_points(patches):
    """Each patch's 16 world points in patchline's axes, rows = i = u."""
    return [[patchline_from_pov(q) for q in p.world_points()] for p in patches]


def write_bpt(patches, out):
    """patchline .bpt: count, then per patch '3 3' and 16 points, rows = i = u."""
    bptconv.write_bpt(bpt_points(patches), out)


def parse_defines(items):
    d = {}
    for item in items or []:
        if "=" not in item:
            raise ValueError("--define needs NAME=VALUE, got %r" % item)
        name, value = item.split("=", 1)
        if not re.fullmatch(r"[A-Za-z_][A-Za-z_0-9]*", name):
            raise ValueError("--define: bad name %r" % name)
        d[name] = value
    return d


def main(argv=None):
    ap = argparse.ArgumentParser(description="POV-Ray bicubic_patch objects -> patchline .bpt")
    ap.add_argument("scene")
    ap.add_argument("-o", "--output", help="output .bpt (default: stdout)")
    ap.add_argument("--object", help="convert only the declared object NAME")
    ap.add_argument("--define", action="append", metavar="NAME=VALUE",
                    help="a float or vector for an identifier the file does not declare")
    ap.add_argument("--ignore-shapes", action="store_true",
                    help="skip shapes other than bicubic_patch instead of refusing them")
    a = ap.parse_args(argv)
    def convert():
        defines = parse_defines(a.define)
        return bpt_points(parse_file(a.scene, a.object, defines, a.ignore_shapes,
                                     lambda m: print("pov2bpt: " + m, file=sys.stderr)))
    return bptconv.run("pov2bpt", a.output, convert, (PovError, ValueError, OSError))


if __name__ == "__main__":
    sys.exit(main())
