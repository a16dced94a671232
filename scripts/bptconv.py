"""bptconv.py - what the model converters (scripts/pov2bpt.py,
scripts/rib2bpt.py) share: writing patchline's .bpt, and the end of their
command line (write the file, report the count, or the error)."""
import sys


def write_bpt(patches, out):
    """patchline .bpt: the count, then per patch '3 3' and its 16 points
    (x y z in patchline's axes, rows i = u), each as %.17g."""
    out.write("%d\n" % len(patches))
    for pts in patches:
        out.write("3 3\n")
        for q in pts:
            out.write("%.17g %.17g %.17g\n" % tuple(q))


def run(prog, output, convert, errors):
    """convert() gives the patches (16 points each); written to the file
    output, or to stdout when it is None. prog prefixes the messages on
    stderr. Returns the exit code: 0, or 1 after one of the exception types
    errors (the message names it)."""
    try:
        patches = convert()
        if output:
            with open(output, "w") as f:
                write_bpt(patches, f)
        else:
            write_bpt(patches, sys.stdout)
    except errors as e:
        print("%s: %s" % (prog, e), file=sys.stderr)
        return 1
    print("%s: %d patch%s" % (prog, len(patches), "" if len(patches) == 1 else "es"),
          file=sys.stderr)
    return 0
