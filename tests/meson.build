shared_data = meson.project_source_root() / '..' / 'shared' / 'data'
test_env = environment()
test_env.set('PL_SHARED_DATA', shared_data)
test_env.set('PL_TEST_DATA', meson.current_source_dir() / 'data')
test_env.set('PL_CLI', patchline_exe.full_path())
test_env.set('PL_DOCS', meson.project_source_root() / 'docs')

# The RP2040 board image and its emulator (issue 7, CONTRACT 1): PL_FW_IMAGE,
# PL_EMU_SERVE and PL_NODE are set only when the image is built and rp2040js
# is installed (scripts/setup.sh: npm ci --prefix firmware/emu); a test that
# needs them skips without (and depends on fw_targets).
node_prog = find_program('node', 'nodejs', required : false)
have_fw_emu = fw_targets.length() > 0 and node_prog.found() and import('fs').exists(
  meson.project_source_root() / 'firmware' / 'emu' / 'node_modules' / 'rp2040js' / 'package.json')
if fw_targets.length() > 0
  test_env.set('PL_FW_UF2', fw_uf2.full_path())
endif
if have_fw_emu
  test_env.set('PL_FW_IMAGE', fw_image.full_path())
  test_env.set('PL_EMU_SERVE', meson.project_source_root() / 'firmware' / 'emu' / 'serve.mjs')
  test_env.set('PL_NODE', node_prog.full_path())
endif

# The independent coverage reference, the scene fixture and the CLI runner shared
# by the tests.
ref_lib = static_library('refimage', 'refimage.c', 'fixture.c', 'runcli.c', dependencies : [core_dep, cmocka_dep])

foreach t : ['scene', 'camera', 'bezier', 'engine_float', 'cli', 'hwcfg',
             'fx', 'su', 'sg', 'zb', 'lo', 'ps', 'rtl', 'rtl_skip',
             'vcd', 'trace', 'perline', 'plot', 'synth',
             'raycast', 'compare', 'sweep', 'vertexerr', 'link', 'cull', 'shading']
  exe = executable('test_' + t, 'test_' + t + '.c', link_with : ref_lib, dependencies : [core_dep, cmocka_dep])
  test(t, exe, env : test_env, timeout : 900, depends : [patchline_exe])
endforeach

zlib_dep = dependency('zlib', required : true)
test('board', executable('test_board', 'test_board.c', dependencies : [core_dep, cmocka_dep, zlib_dep]),
  env : test_env)
test('stream', executable('test_stream', 'test_stream.c', link_with : ref_lib,
    dependencies : [core_dep, cmocka_dep, zlib_dep]),
  env : test_env, timeout : 600, depends : [patchline_exe])

# End to end through real libusb under umockdev (no hardware): the harness
# serves the device; patchline and a deliberately broken host run preloaded.
umockdev_dep = dependency('umockdev-1.0', required : get_option('usb'))
if usb_dep.found() and umockdev_dep.found()
  broken_host = executable('usb_broken_host', 'usb_broken_host.c', dependencies : [usb_dep],
    include_directories : fw_inc)
  usb_env = environment()
  usb_env.set('PL_CLI', patchline_exe.full_path())
  usb_env.set('PL_BROKEN_HOST', broken_host.full_path())
  test('usb', executable('test_usb', 'test_usb.c', dependencies : [core_dep, umockdev_dep]),
    env : usb_env, timeout : 600, depends : [patchline_exe, broken_host])
endif

# The board image (issue 7): the UF2 writer, and the image itself in rp2040js.
uf2_env = test_env
uf2_env.set('PL_UF2CONV', uf2conv.full_path())
test('uf2', executable('test_uf2', 'test_uf2.c', link_with : [ref_lib, uf2_lib],
    include_directories : uf2_inc, dependencies : [core_dep, cmocka_dep]),
  env : uf2_env, depends : [uf2conv] + fw_targets)
if node_prog.found()
  test('st7789_model', node_prog, args : [meson.current_source_dir() / 'fw' / 'test_st7789.mjs'], timeout : 60)
  test('fw_emu', node_prog, args : [meson.current_source_dir() / 'fw' / 'test_fw_emu.mjs'],
    env : test_env, depends : fw_targets + [patchline_exe], timeout : 300)
endif
