# The SU in SystemVerilog (su.sv), its Verilated models and their C interface
# (su_hdl.h). docs/hdl.md. Without verilator (or a C++ compiler) the interface
# is su_hdl_none.c: no models, and sim.su=verilator is refused.
#
# One Verilator build per parameter set below (each about 45 s on 2 cores):
#   d16  the default configuration (su.adders 16, default formats, stack 16):
#        co-simulation (sim.su=verilator) and the real frames of the lockstep test;
#   a5   su.adders 5, narrow formats (xy 13.6, z 20, w 3.16, attr 10, normals
#        12), a 2-entry stack: saturation, wrap-around and spills are common;
#   a48  su.adders 48 (2 points a TEST cycle, 8 curves a SPLIT cycle), xy 11.4,
#        z 16, w 2.12, attr 8, normals 10, a 1-entry stack.
# These three are su.projection = affine; the e* models are exact:
#   e16  the default configuration (exact, su.adders 16, su.multipliers 32,
#        fmt.h_bits 24): co-simulation in the default mode and real frames;
#   e5   su.adders 5, su.multipliers 3, a5's formats with fmt.h_bits 16, stack 2;
#   e48  su.adders 48, su.multipliers 7, xy 15.16 with fmt.h_bits 26 (xy + h
#        = 58 bits: su.c's 128-bit flatness path), z 16, w 2.12, stack 1.
hdl_fmt_d = {'xy_int' : 15, 'xy_frac' : 8, 'z_bits' : 24, 'w_int' : 3, 'w_frac' : 20, 'attr_bits' : 12,
             'normal_bits' : 14}
hdl_fmt_a5 = {'xy_int' : 13, 'xy_frac' : 6, 'z_bits' : 20, 'w_int' : 3, 'w_frac' : 16, 'attr_bits' : 10,
              'normal_bits' : 12}
hdl_fmt_a48 = {'xy_int' : 11, 'xy_frac' : 4, 'z_bits' : 16, 'w_int' : 2, 'w_frac' : 12, 'attr_bits' : 8,
               'normal_bits' : 10}
hdl_affine = {'exact' : 0, 'h_bits' : 24, 'mults' : 32}
hdl_models = [
  {'name' : 'd16', 'adders' : 16, 'stack_depth' : 16, 'has_cull' : 1} + hdl_fmt_d + hdl_affine,
  {'name' : 'a5', 'adders' : 5, 'stack_depth' : 2, 'has_cull' : 1} + hdl_fmt_a5 + hdl_affine,
  {'name' : 'a48', 'adders' : 48, 'stack_depth' : 1, 'has_cull' : 1} + hdl_fmt_a48 + hdl_affine,
  {'name' : 'e16', 'adders' : 16, 'stack_depth' : 16, 'has_cull' : 1, 'exact' : 1, 'h_bits' : 24,
   'mults' : 32} + hdl_fmt_d,
  {'name' : 'e5', 'adders' : 5, 'stack_depth' : 2, 'has_cull' : 1, 'exact' : 1, 'h_bits' : 16,
   'mults' : 3} + hdl_fmt_a5,
  {'name' : 'e48', 'adders' : 48, 'stack_depth' : 1, 'has_cull' : 1, 'exact' : 1, 'h_bits' : 26,
   'mults' : 7} + hdl_fmt_a48 + {'xy_int' : 15, 'xy_frac' : 16},
]
# The parameters of su.sv, in the order of su_hdl_models.c's entries.
hdl_params = [['ADDERS', 'adders'], ['XY_INT', 'xy_int'], ['XY_FRAC', 'xy_frac'], ['Z_BITS', 'z_bits'],
              ['W_INT', 'w_int'], ['W_FRAC', 'w_frac'], ['A_BITS', 'attr_bits'], ['N_BITS', 'normal_bits'],
              ['STACK_DEPTH', 'stack_depth'], ['HAS_CULL', 'has_cull'], ['EXACT', 'exact'],
              ['H_BITS', 'h_bits'], ['MULTS', 'mults']]
hdl_inc = include_directories('.')
hdl_src = files('su_ports.c')
hdl_links = []
if have_verilator
  vroot = run_command(verilator_prog, '--getenv', 'VERILATOR_ROOT', check : true).stdout().strip()
  vinc = include_directories(vroot / 'include', vroot / 'include' / 'vltstd', is_system : true)
  thread_dep = dependency('threads')
  verilated_lib = static_library('verilated', vroot / 'include' / 'verilated.cpp',
    vroot / 'include' / 'verilated_threads.cpp',
    include_directories : vinc, dependencies : thread_dep,
    override_options : ['warning_level=0', 'werror=false', 'cpp_std=c++17'])
  hdl_links += verilated_lib
  decls = ''
  entries = ''
  foreach m : hdl_models
    n = m['name']
    gargs = []
    vals = []
    foreach p : hdl_params
      gargs += '-G@0@=@1@'.format(p[0], m[p[1]])
      vals += '@0@'.format(m[p[1]])
    endforeach
    vt = custom_target('vsu_' + n,
      input : 'su.sv',
      output : ['libVsu_' + n + '.a', 'Vsu_' + n + '.h'],
      command : [find_program('python3'), files('verilate.py'), verilator_prog, '@INPUT@', n, '@OUTDIR@',
                 '@OUTPUT0@', '@OUTPUT1@'] + gargs)
    hdl_links += static_library('su_hdl_' + n, 'su_hdl_model.cpp', vt[1],
      cpp_args : ['-DSU_HDL_HEADER="Vsu_' + n + '.h"', '-DSU_HDL_CLASS=Vsu_' + n,
                  '-DSU_HDL_FACTORY=su_hdl_new_' + n],
      include_directories : [hdl_inc, rtl_inc, vinc],
      override_options : ['cpp_std=c++17'],
      link_with : vt[0])
    decls += 'su_hdl_t *su_hdl_new_@0@(void);\n'.format(n)
    entries += '    {"@0@", @1@, su_hdl_new_@0@},\n'.format(n, ', '.join(vals))
  endforeach
  models_c = configure_file(input : 'su_hdl_models.c.in', output : 'su_hdl_models.c',
    configuration : {'DECLS' : decls, 'ENTRIES' : entries, 'N' : hdl_models.length()})
  hdl_src += [files('su_hdl.cpp'), models_c]
else
  hdl_src += files('su_hdl_none.c')
endif
hdl_incs = [hdl_inc, rtl_inc]
hdl_deps = []
if have_verilator
  hdl_incs += vinc
  hdl_deps += thread_dep
endif
hdl_lib = static_library('patchline_hdl', hdl_src,
  include_directories : hdl_incs,
  override_options : ['cpp_std=c++17'],
  link_with : hdl_links)
hdl_dep = declare_dependency(link_with : hdl_lib, include_directories : hdl_inc, dependencies : hdl_deps)

# ninja -C build synth-su: yosys + nextpnr-ice40 for several su.adders (slow:
# not built by default, not a test). Writes build/hdl/synth-su.json.
yosys_prog = find_program('yosys', required : false)
nextpnr_prog = find_program('nextpnr-ice40', required : false)
if yosys_prog.found() and nextpnr_prog.found()
  run_target('synth-su',
    command : [find_program('python3'), files('synth.py'), '--yosys', yosys_prog, '--nextpnr', nextpnr_prog,
               '--src', meson.current_source_dir(), '--out', meson.current_build_dir()])
endif
