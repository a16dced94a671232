project('patchline', 'c',
  version : '0.1.0',
  license : 'MIT',
  meson_version : '>=1.0.0',
  default_options : ['c_std=c11', 'warning_level=3', 'buildtype=debugoptimized', 'b_ndebug=if-release'])

cc = meson.get_compiler('c')
add_project_arguments(cc.get_supported_arguments([
  '-D_POSIX_C_SOURCE=200809L',
  '-Wshadow', '-Wstrict-prototypes', '-Wmissing-prototypes', '-Wpointer-arith',
  '-Wformat=2', '-Wvla', '-Wcast-qual', '-Wundef',
]), language : 'c')

m_dep = cc.find_library('m', required : true)
png_dep = dependency('libpng', required : true)
json_dep = dependency('json-c', required : true)
inih_dep = dependency('inih', required : true)
usb_dep = dependency('libusb-1.0', required : get_option('usb'))
cmocka_dep = dependency('cmocka', required : get_option('tests'))
threads_dep = dependency('threads') # the PNG encoder's thread (src/io/image.c)

# The Verilated SU (hdl/): needs verilator and a C++ compiler; optional.
verilator_prog = find_program('verilator', required : get_option('hdl'))
have_verilator = verilator_prog.found() and add_languages('cpp', required : get_option('hdl'), native : false)

conf = configuration_data()
conf.set('PL_HAVE_USB', usb_dep.found() ? 1 : 0)
conf.set('PL_HAVE_VERILATOR', have_verilator ? 1 : 0)
conf.set_quoted('PL_VERSION', meson.project_version())
conf.set_quoted('PL_SHARED_DATA_DIR', meson.project_source_root() / '..' / 'shared' / 'data')
configure_file(output : 'pl_config.h', configuration : conf)
config_inc = include_directories('.')
# The wire protocol, include/pl_proto.h: one header for the host streamer,
# the board (firmware/), the link model (rtl_model/link.c) and the tests.
proto_inc = include_directories('include')

subdir('rtl_model')
subdir('hdl')

# Host library: everything but main(), so tests and fuzzers link the same code.
core_src = files(
  'src/pl_error.c',
  'src/scene/scene.c',
  'src/scene/scene_obj.c',
  'src/scene/teaset_data.c',
  'src/scene/camera.c',
  'src/scene/bezier.c',
  'src/engines/engine.c',
  'src/engines/shading.c',
  'src/engines/numerics.c',
  'src/engines/lc_loop.c',
  'src/engines/engine_float.c',
  'src/engines/aa_float.c',
  'src/engines/vis_float.c',
  'src/rtl_host/engine_rtl.c',
  'src/scene/sstream.c',
  'src/rtl_host/rtl_shade.c',
  'src/rtl_host/hwcfg.c',
  'src/engines/ysort.c',
  'src/prof/stats.c',
  'src/io/image.c',
  'src/cli/parse_opt.c',
  'src/io/fileio.c',
  'src/cli/cli_common.c',
  'src/cli/cli_vis.c',
  'src/cli/render_cmd.c',
  'src/prof/gnuplot.c',
  'src/cli/plot_cmd.c',
  'src/prof/vcd.c',
  'src/prof/trace.c',
  'src/prof/perline.c',
  'src/scene/synth.c',
  'src/engines/engine_raycast.c',
  'src/engines/engine_blinn.c',
  'src/engines/grow.c',
  'src/engines/engine_combined.c',
  'src/engines/engine_whitted.c',
  'src/prof/vertexerr.c',
  'src/prof/compare.c',
  'src/cli/compare_cmd.c',
  'src/cli/sweep_cmd.c',
  'src/sweep/sweep_plan.c',
  'src/sweep/sweep_run.c',
  'src/sweep/sweep_csv.c',
  'src/sweep/sweep_table.c',
  'src/sweep/sweep_plot.c',
  'src/sweep/sweep_pool.c',
  'src/sweep/sweep_cluster.c',
  'firmware/core/plb.c',
  'firmware/core/rld565.c',
  'src/stream/stream_enc.c',
  'src/stream/transport_virtual.c',
  'src/cli/stream_cmd.c',
)
if usb_dep.found()
  core_src += files('src/stream/transport_libusb.c')
endif
core_inc = include_directories('src', 'src/scene', 'src/engines', 'src/rtl_host', 'src/prof',
  'src/stream', 'src/cli', 'src/io', 'src/sweep')
# The board's portable core, with the wire protocol.
fw_inc = include_directories('include', 'firmware/core')
core_lib = static_library('patchline_core', core_src,
  include_directories : [core_inc, config_inc, fw_inc],
  dependencies : [m_dep, png_dep, json_dep, inih_dep, rtl_dep, hdl_dep, usb_dep, threads_dep])
core_dep = declare_dependency(link_with : core_lib,
  include_directories : [core_inc, config_inc, fw_inc],
  dependencies : [m_dep, png_dep, json_dep, inih_dep, rtl_dep, hdl_dep, usb_dep, threads_dep])

# The board's portable core must stay freestanding C99 (the firmware builds it).
static_library('plb_freestanding', 'firmware/core/plb.c', 'firmware/core/rld565.c', 'firmware/core/panel.c',
  include_directories : fw_inc,
  override_options : ['c_std=c99', 'werror=true'],
  c_args : ['-ffreestanding'])

# The CLI lands at build/patchline.
patchline_exe = executable('patchline', 'src/main.c',
  dependencies : [core_dep], install : true)

# docs/stats.md is generated from the stats registries: `ninja -C build stats-doc`.
stats_doc_exe = executable('stats_doc', 'src/prof/stats_doc.c', dependencies : [core_dep])
run_target('stats-doc', command : [stats_doc_exe, meson.project_source_root() / 'docs' / 'stats.md'])

subdir('firmware')

if cmocka_dep.found()
  subdir('tests')
endif

if get_option('fuzz')
  subdir('fuzz')
endif

subdir('bench')
