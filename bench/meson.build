# Benchmarks: `meson test -C build --benchmark -v` runs both; each also runs
# directly (build/bench/bench_rtl, build/bench/bench_suite [OUTDIR]).
bench_rtl = executable('bench_rtl', 'bench_rtl.c', dependencies : [core_dep])
benchmark('rtl_vs_float', bench_rtl, args : ['5', '512'], timeout : 1800)
# Engine whitted against float; with OUTDIR also pictures of its edges.
bench_whitted = executable('bench_whitted', 'bench_whitted.c', dependencies : [core_dep])
benchmark('whitted_vs_float', bench_whitted, args : ['5', '512'], timeout : 1800)

# The profiling suite: tables on stdout, CSV and PNG files in build/bench-out.
bench_suite = executable('bench_suite', 'bench_suite.c', dependencies : [core_dep])
benchmark('suite', bench_suite, args : [meson.project_build_root() / 'bench-out'], timeout : 1800)
bench_stream = executable('bench_stream', 'bench_stream.c', dependencies : [core_dep])
benchmark('stream', bench_stream, timeout : 600)
