# Benchmarks: `meson test -C build --benchmark -v` runs both; each also runs
# directly (build/bench/bench_rtl, build/bench/bench_suite [OUTDIR]).
bench_rtl = executable('bench_rtl', 'bench_rtl.c', dependencies : [core_dep])
benchmark('rtl_vs_float', bench_rtl, args : ['5', '512'], timeout : 1800)

# The profiling suite: tables on stdout, CSV and PNG files in build/bench-out.
bench_suite = executable('bench_suite', 'bench_suite.c', dependencies : [core_dep])
benchmark('suite', bench_suite, args : [meson.project_build_root() / 'bench-out'], timeout : 1800)
bench_stream = executable('bench_stream', 'bench_stream.c', dependencies : [core_dep])
benchmark('stream', bench_stream, timeout : 600)

# Issue 8's results: every engine in engine_list on the tea set against the
# ray-cast ground truth (time, memory, coverage); `--figure FILE.png` draws
# the side-by-side figure instead (bench/README.md).
bench_engines = executable('bench_engines', 'bench_engines.c', dependencies : [core_dep])
benchmark('engines', bench_engines,
  args : ['--runs', '3', '--csv', meson.project_build_root() / 'bench-out' / 'engines.csv',
          '--json', meson.project_build_root() / 'bench-out' / 'engines.json'],
  timeout : 1800)
