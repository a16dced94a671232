# libFuzzer targets: configure a separate build with CC=clang -Dfuzz=true (see .ci/run).
# The parser sources are compiled into each target with the fuzzer's coverage
# instrumentation rather than linked from the uninstrumented core library.
fuzz_args = ['-fsanitize=fuzzer,address,undefined', '-fno-sanitize-recover=all']
parser_src = files('../src/io/fileio.c', '../src/scene/scene.c', '../src/scene/scene_obj.c', '../src/scene/synth.c', '../src/scene/teaset_data.c', '../src/pl_error.c')
foreach t : ['bpt', 'obj', 'opt']
  executable('fuzz_' + t, 'fuzz_' + t + '.c', parser_src, files('../src/cli/parse_opt.c'),
    include_directories : [core_inc, config_inc],
    dependencies : [m_dep],
    c_args : fuzz_args, link_args : fuzz_args)
endforeach
executable('fuzz_ini', 'fuzz_ini.c',
  files('../src/rtl_host/hwcfg.c', '../src/io/fileio.c', '../src/cli/parse_opt.c', '../src/pl_error.c', '../rtl_model/rtl_config.c'),
  include_directories : [core_inc, config_inc, rtl_inc],
  dependencies : [m_dep, inih_dep], c_args : fuzz_args, link_args : fuzz_args)
executable('fuzz_board', 'fuzz_board.c',
  files('../firmware/core/plb.c', '../firmware/core/rld565.c'),
  include_directories : [fw_inc, include_directories('../tests')], c_args : fuzz_args, link_args : fuzz_args)

# The command line in-process: the whole host core compiled with the fuzzer's
# instrumentation. fuzz_grid and fuzz_rows call sweep's parsers (src/sweep/)
# through the core; fuzz_csv includes plot_cmd.c to reach its static parser
# (the archive's copy is then never pulled).
# sim.su = verilator is not fuzzed: the core links the build without a
# Verilated SU (hdl/su_hdl_none.c refuses the key).
fuzz_hdl_none = static_library('fuzz_hdl_none', files('../hdl/su_hdl_none.c'),
  include_directories : [hdl_inc, rtl_inc], c_args : fuzz_args)
fuzz_core = static_library('fuzz_core', core_src,
  include_directories : [core_inc, config_inc, fw_inc, hdl_inc],
  dependencies : [m_dep, png_dep, json_dep, inih_dep, rtl_dep, usb_dep],
  link_with : fuzz_hdl_none,
  c_args : fuzz_args)
fuzz_core_dep = declare_dependency(link_with : [fuzz_core, fuzz_hdl_none],
  include_directories : [core_inc, config_inc, fw_inc, hdl_inc],
  dependencies : [m_dep, png_dep, json_dep, inih_dep, rtl_dep, usb_dep])
foreach t : ['cli', 'random', 'grid', 'rows', 'csv']
  executable('fuzz_' + t, 'fuzz_' + t + '.c', 'fuzz_util.c',
    dependencies : [fuzz_core_dep], c_args : fuzz_args, link_args : fuzz_args)
endforeach
