"""converter_test.py - what the tests of the model converters
(tests/test_pov2bpt.py, tests/test_rib2bpt.py) share: the script's module on
sys.path, a parse through a temporary file, the point comparison, and the
end-to-end check of a converter's command line (a refused file, a converted
one that patchline renders)."""
import os
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
SCRIPTS = os.path.join(HERE, "..", "scripts")
sys.dont_write_bytecode = True  # no __pycache__ in the source tree
sys.path.insert(0, SCRIPTS)


def script(name):
    """The path of scripts/NAME.py."""
    return os.path.join(SCRIPTS, name + ".py")


def parse_text(module, suffix, text, **kw):
    """module.parse_file on text written to a temporary file NAME.suffix;
    (the result, the file's name)."""
    with tempfile.NamedTemporaryFile("w", suffix=suffix, delete=False) as f:
        f.write(text)
    try:
        return module.parse_file(f.name, **kw), f.name
    finally:
        os.unlink(f.name)


def close(a, b):
    return all(abs(x - y) < 1e-12 for x, y in zip(a, b))


def _run(argv):
    return subprocess.run(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, universal_newlines=True)


def check_cli(test, name, suffix, bad_text, bad_message, good_text):
    """The converter scripts/NAME.py from the command line: bad_text is
    refused with exit 1, a message bad_message % path on stderr and no
    output file; good_text converts, and (with PL_CLI) patchline renders the
    result into a non-empty PNG with its stats."""
    with tempfile.TemporaryDirectory() as d:
        bad = os.path.join(d, "bad" + suffix)
        with open(bad, "w") as f:
            f.write(bad_text)
        r = _run([sys.executable, script(name), bad, "-o", os.path.join(d, "o.bpt")])
        test.assertEqual(r.returncode, 1)
        test.assertIn(bad_message % bad, r.stderr)
        test.assertFalse(os.path.exists(os.path.join(d, "o.bpt")))
        good = os.path.join(d, "good" + suffix)
        with open(good, "w") as f:
            f.write(good_text)
        bpt = os.path.join(d, "good.bpt")
        r = _run([sys.executable, script(name), good, "-o", bpt])
        test.assertEqual(r.returncode, 0, r.stderr)
        cli = os.environ.get("PL_CLI")
        if cli:
            # patchline reads it back and draws something
            png = os.path.join(d, "good.png")
            r = _run([cli, "render", bpt, "--size", "64x64", "--quiet", "-o", png, "--stats",
                      os.path.join(d, "s.json")])
            test.assertEqual(r.returncode, 0, r.stderr)
            test.assertTrue(os.path.getsize(png) > 0)
