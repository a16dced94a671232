#!/usr/bin/env python3
"""Sum a callgrind profile of bench_rtl by block (docs/profiling.md, "SG, ZB and the clock").

    valgrind --tool=callgrind --callgrind-out-file=cg.out build/bench/bench_rtl 1 512
    bench/cg_groups.py cg.out [more.out ...]

Each group is the inclusive instruction count of the block's tick, quiet and
skip functions. "clock" is rtl_pipe_run less the blocks and the step hook:
the run loop's own checks, the runs' loops and the FIFOs' samples.
"""
import os
import re
import subprocess
import sys

GROUPS = [
    ("SU", ["su_tick", "su_skip", "su_quiet"]),
    ("SG", ["sg_tick", "sg_quiet", "sg_skip"]),
    ("ZB", ["zb_tick", "zb_quiet", "zb_skip", "zb_span_ticks", "zb_run_ok"]),
    ("PS", ["ps_tick", "ps_quiet", "ps_skip"]),
    ("LO+bus+link", ["lo_tick", "lo_quiet", "lo_skip", "lo_link_need", "mem_tick", "mem_quiet", "mem_skip",
                     "link_tick", "link_quiet", "link_skip"]),
    ("hook", ["on_step", "rtl_pipe_done"]),
]


def inclusive(path):
    """Inclusive Ir by function name. A function's entry under its own .c file
    is its whole cost; the entries of lines inlined from headers (fx.h:zb_tick)
    are parts of it and are left out. Run from / so that callgrind_annotate
    shortens no path (it splits a function in two when it does)."""
    out = subprocess.run(["callgrind_annotate", "--inclusive=yes", "--auto=no", "--threshold=100",
                          os.path.abspath(path)], capture_output=True, text=True, check=True, cwd="/").stdout
    d = {}
    for line in out.splitlines():
        m = re.match(r"\s*([\d,]+) \([^)]*\)\s+(\S+):(\S+) \[", line)
        if m and m.group(2).endswith(".c"):
            d[m.group(3)] = d.get(m.group(3), 0) + int(m.group(1).replace(",", ""))
    return d


def main(paths):
    if not paths:
        sys.exit(__doc__)
    for path in paths:
        d = inclusive(path)
        got = {name: sum(d.get(f, 0) for f in fns) for name, fns in GROUPS}
        rr, lcf, run = d.get("rtl_render", 0), d.get("lcf_render", 0), d.get("rtl_pipe_run", 0)
        if not rr or not lcf or not run:
            sys.exit(f"{path}: no rtl_render, lcf_render or rtl_pipe_run (a bench_rtl profile?)")
        clock = run - sum(got.values())
        print(f"{path}: rtl_render {rr / 1e6:.1f} M, lcf_render {lcf / 1e6:.1f} M, rtl/float {rr / lcf:.3f}")
        print("  " + ", ".join(f"{k} {v / 1e6:.1f}" for k, v in got.items()) +
              f", clock {clock / 1e6:.1f}, outside rtl_pipe_run {(rr - run) / 1e6:.1f} (M)")


if __name__ == "__main__":
    main(sys.argv[1:])
