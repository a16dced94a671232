# Benchmarks: `meson test -C build --benchmark -v` runs both; each also runs
# directly (build/bench/bench_rtl, build/bench/bench_suite [OUTDIR]).
bench_rtl = executable('bench_rtl', 'bench_rtl.c', dependencies : [core_dep])
benchmark('rtl_vs_float', bench_rtl, args : ['5', '512'], timeout : 1800)

# The profiling suite: tables on stdout, CSV and PNG files in build/bench-out.
bench_suite = executable('bench_suite', 'bench_suite.c', dependencies : [core_dep])
benchmark('suite', bench_suite, args : [meson.project_build_root() / 'bench-out'], timeout : 1800)
bench_stream = executable('bench_stream', 'bench_stream.c', dependencies : [core_dep])
benchmark('stream', bench_stream, timeout : 600)
# Engine blinn against raycast and float on the tea set; fails when the 512x512
# teapot takes more than 10 s (the issue's "seconds, not minutes").
bench_blinn = executable('bench_blinn', 'bench_blinn.c', dependencies : [core_dep])
benchmark('blinn', bench_blinn, args : ['3', '256', '512', '1024'], timeout : 1800)
# Not a benchmark: the figure of docs/engine-blinn.md (engine blinn's edge points).
executable('blinn_edges', 'blinn_edges.c', dependencies : [core_dep])
