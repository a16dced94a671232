shared_data = meson.project_source_root() / '..' / 'shared' / 'data'
test_env = environment()
test_env.set('PL_SHARED_DATA', shared_data)
test_env.set('PL_TEST_DATA', meson.current_source_dir() / 'data')
test_env.set('PL_CLI', patchline_exe.full_path())
test_env.set('PL_DOCS', meson.project_source_root() / 'docs')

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

# Engine whitted (docs/engine-whitted.md).
test('engine_whitted', executable('test_engine_whitted', 'test_engine_whitted.c', link_with : ref_lib,
    dependencies : [core_dep, cmocka_dep]),
  env : test_env, timeout : 900, depends : [patchline_exe])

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
