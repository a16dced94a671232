# Benchmarks: `meson test -C build --benchmark -v` runs both; each also runs
# directly (build/bench/bench_rtl, build/bench/bench_suite [OUTDIR]).
# bench_util.c: the frame set-up, medians and clock they share.
bench_util = static_library('bench_util', 'bench_util.c', dependencies : [core_dep])
bench_rtl = executable('bench_rtl', 'bench_rtl.c', link_with : bench_util, dependencies : [core_dep])
benchmark('rtl_vs_float', bench_rtl, args : ['5', '512'], timeout : 1800)
# Engine whitted against float; with OUTDIR also pictures of its edges.
bench_whitted = executable('bench_whitted', 'bench_whitted.c', link_with : bench_util, dependencies : [core_dep])
benchmark('whitted_vs_float', bench_whitted, args : ['5', '512'], timeout : 1800)

# The profiling suite: tables on stdout, CSV and PNG files in build/bench-out.
bench_suite = executable('bench_suite', 'bench_suite.c', link_with : bench_util, dependencies : [core_dep])
benchmark('suite', bench_suite, args : [meson.project_build_root() / 'bench-out'], timeout : 1800)
bench_stream = executable('bench_stream', 'bench_stream.c', dependencies : [core_dep])
benchmark('stream', bench_stream, timeout : 600)

# The RP2040 board image in rp2040js: CPU cycles per received byte
# and per frame, and whether 133 MHz keeps up with full-speed USB.
fw_node = find_program('node', 'nodejs', required : false)
if fw_targets.length() > 0 and fw_node.found() and import('fs').exists(
    meson.project_source_root() / 'firmware' / 'emu' / 'node_modules' / 'rp2040js' / 'package.json')
  benchmark('fw_cycles', fw_node, args : [meson.current_source_dir() / 'fw_cycles.mjs', fw_image.full_path(),
      '--profile', fw_out[0].full_path(), '--cli', patchline_exe.full_path()],
    depends : fw_targets + [patchline_exe], timeout : 600)
endif

# The end-to-end stream to the board through libusb, umockdev and the bridge
# (docs/firmware-e2e.md): wall time, URBs, bytes, and the firmware's CPU cycles
# per byte and per frame in rp2040js; plb_linedev when the emulator is absent.
if is_variable('plb_linedev') and is_variable('usb_bridge_lib')
  fw_e2e_env = environment()
  fw_e2e_env.set('PL_CLI', patchline_exe.full_path())
  fw_e2e_env.set('PL_LINEDEV', plb_linedev.full_path())
  if fw_emu_ready
    fw_e2e_env.set('PL_NODE', fw_emu_node.full_path())
    fw_e2e_env.set('PL_EMU_SERVE', fw_emu_serve)
    fw_e2e_env.set('PL_FW_IMAGE', meson.project_build_root() / 'firmware' / 'patchline-board.bin')
  endif
  bench_fw_e2e = executable('bench_fw_e2e', 'bench_fw_e2e.c', link_with : usb_bridge_lib,
    include_directories : include_directories('../tests'), dependencies : [umockdev_dep])
  benchmark('fw_e2e', bench_fw_e2e, args : ['10'], env : fw_e2e_env, timeout : 1800,
    depends : [patchline_exe, plb_linedev])
endif
# The visibility modes' cost per mode (docs/visibility.md).
bench_vis = executable('bench_vis', 'bench_vis.c', link_with : bench_util, dependencies : [core_dep])
benchmark('vis', bench_vis, args : ['3', '256', '512'], timeout : 1800)
# Engine blinn against raycast and float on the tea set; fails when the 512x512
# teapot takes more than 10 s (the goal: "seconds, not minutes").
bench_blinn = executable('bench_blinn', 'bench_blinn.c', link_with : bench_util, dependencies : [core_dep])
benchmark('blinn', bench_blinn, args : ['3', '256', '512', '1024'], timeout : 1800)
# Not a benchmark: the figure of docs/engine-blinn.md (engine blinn's edge points).
executable('blinn_edges', 'blinn_edges.c', link_with : bench_util, dependencies : [core_dep])
# The engines' results: every engine in engine_list on the tea set against the
# ray-cast ground truth (time, memory, coverage); `--figure FILE.png` draws
# the side-by-side figure instead (bench/README.md).
bench_engines = executable('bench_engines', 'bench_engines.c', link_with : bench_util, dependencies : [core_dep])
benchmark('engines', bench_engines,
  args : ['--runs', '3', '--csv', meson.project_build_root() / 'bench-out' / 'engines.csv',
          '--json', meson.project_build_root() / 'bench-out' / 'engines.json'],
  timeout : 1800)
# Speed and scale (README "Speed and scale"): simulated cycles per second and
# rtl/float on the tea set, the time split of `patchline render`, peak memory
# and time of random:N from 10 to 10^6 patches; --plot draws
# docs/speed_scale.png's four panels.
bench_scale = executable('bench_scale', 'bench_scale.c', link_with : bench_util,
  dependencies : [core_dep, json_dep])
benchmark('scale', bench_scale, args : [patchline_exe.full_path(), meson.project_build_root() / 'bench-out' / 'scale',
    '--plot', meson.project_build_root() / 'bench-out' / 'scale' / 'speed_scale.png'],
  depends : [patchline_exe], timeout : 1800)

# The Verilated SU against the C model, simulated SU cycles per second on the
# same piece stream (docs/hdl.md).
if have_verilator
  bench_hdl = executable('bench_hdl', 'bench_hdl.c', '../hdl/lockstep.c', '../tests/su_capture.c',
    link_with : bench_util, include_directories : include_directories('../tests'), dependencies : [core_dep])
  benchmark('hdl_vs_c', bench_hdl, args : ['5', 'teapot', '512'], timeout : 1800)
endif
