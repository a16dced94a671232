fs = import('fs')
shared_data = meson.project_source_root() / '..' / 'shared' / 'data'
test_env = environment()
test_env.set('PL_SHARED_DATA', shared_data)
test_env.set('PL_TEST_DATA', meson.current_source_dir() / 'data')
test_env.set('PL_CLI', patchline_exe.full_path())
test_env.set('PL_DOCS', meson.project_source_root() / 'docs')

# The RP2040 board image and its emulator: PL_FW_IMAGE,
# PL_EMU_SERVE and PL_NODE are set only when the image is built and rp2040js
# is installed (scripts/setup.sh: npm ci --prefix firmware/emu); a test that
# needs them skips without (and depends on fw_targets).
node_prog = find_program('node', 'nodejs', required : false)
have_fw_emu = fw_targets.length() > 0 and node_prog.found() and import('fs').exists(
  meson.project_source_root() / 'firmware' / 'emu' / 'node_modules' / 'rp2040js' / 'package.json')
if fw_targets.length() > 0
  test_env.set('PL_FW_UF2', fw_uf2.full_path())
  test_env.set('PL_FW_FLASH_UF2', fw_flash_uf2.full_path())
  test_env.set('PL_FW_FLASH_IMAGE', fw_flash_image.full_path())
  test_env.set('PL_BOOT2CRC', meson.project_build_root() / 'firmware-cross' / 'boot2crc')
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
             'fx', 'su', 'sg', 'zb', 'lo', 'ps', 'rtl', 'rtl_skip', 'rtl_store',
             'vcd', 'trace', 'perline', 'plot', 'synth',
             'raycast', 'compare', 'sweep', 'vertexerr', 'link', 'cull', 'shading', 'zb_shade', 'aa', 'vis',
             'engine_blinn', 'engine_combined', 'robust', 'numerics', 'stats', 'iface']
  exe = executable('test_' + t, 'test_' + t + '.c', link_with : ref_lib, dependencies : [core_dep, cmocka_dep])
  test(t, exe, env : test_env, timeout : 900, depends : [patchline_exe])
  if t == 'scene'
    # the comparisons with ../shared/data: SKIP (exit 77) when it is absent
    test('scene_shared', exe, args : ['--shared'], env : test_env)
  endif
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
  # The small libusb hosts share usb_testhost.c (open, send, protocol messages).
  testhost_lib = static_library('usb_testhost', 'usb_testhost.c', dependencies : [usb_dep],
    include_directories : proto_inc)
  broken_host = executable('usb_broken_host', 'usb_broken_host.c', link_with : testhost_lib,
    dependencies : [usb_dep], include_directories : proto_inc)
  usb_env = environment()
  usb_env.set('PL_CLI', patchline_exe.full_path())
  usb_env.set('PL_BROKEN_HOST', broken_host.full_path())
  # usb_bridge.c: the bridge to a board process, and the usbdevfs answers
  # both umockdev devices share (usbdevfs_mock.h)
  usb_bridge_lib = static_library('usb_bridge', 'usb_bridge.c', dependencies : [core_dep, umockdev_dep])
  test('usb', executable('test_usb', 'test_usb.c', link_with : usb_bridge_lib,
      dependencies : [core_dep, umockdev_dep]),
    env : usb_env, timeout : 600, depends : [patchline_exe, broken_host])

  # End to end to a board in another process, over the runner's line protocol
  # (docs/firmware-e2e.md): the native plb_linedev, and the firmware image in
  # rp2040js when the firmware and firmware/emu/node_modules are there.
  reset_host = executable('usb_reset_host', 'usb_reset_host.c', link_with : testhost_lib,
    dependencies : [usb_dep], include_directories : proto_inc)
  info_host = executable('usb_info_host', 'usb_info_host.c', link_with : testhost_lib,
    dependencies : [usb_dep], include_directories : proto_inc)
  plb_linedev = executable('plb_linedev', 'plb_linedev.c', '../firmware/core/plb.c', '../firmware/core/rld565.c',
    '../firmware/core/panel.c', include_directories : fw_inc)
  test_usb_emu = executable('test_usb_emu', 'test_usb_emu.c', link_with : usb_bridge_lib,
    dependencies : [core_dep, cmocka_dep, umockdev_dep, zlib_dep])
  fw_emu_serve = meson.project_source_root() / 'firmware' / 'emu' / 'serve.mjs'
  fw_emu_node = find_program('node', 'nodejs', required : false)
  # The firmware is built when its meson file is there and the cross compiler
  # is found; then a missing image fails the test.
  fw_cross_cc = find_program('arm-none-eabi-gcc', required : false)
  fw_emu_ready = fw_emu_node.found() and fw_cross_cc.found() and fs.exists(fw_emu_serve) and fs.is_dir(
    meson.project_source_root() / 'firmware' / 'emu' / 'node_modules' / 'rp2040js') and fs.exists(
    meson.project_source_root() / 'firmware' / 'meson.build')
  e2e_envs = {}
  foreach dev : ['linedev', 'emu']
    e = environment()
    e.set('PL_CLI', patchline_exe.full_path())
    e.set('PL_BROKEN_HOST', broken_host.full_path())
    e.set('PL_RESET_HOST', reset_host.full_path())
    e.set('PL_INFO_HOST', info_host.full_path())
    e.set('PL_LINEDEV', plb_linedev.full_path())
    e.set('PL_E2E_DEVICE', dev)
    if dev == 'emu' and fw_emu_ready
      # CONTRACT 1: the image the firmware build writes; skipped if absent.
      e.set('PL_NODE', fw_emu_node.full_path())
      e.set('PL_EMU_SERVE', fw_emu_serve)
      e.set('PL_FW_IMAGE', meson.project_build_root() / 'firmware' / 'patchline-board.bin')
    endif
    e2e_envs += {dev : e}
  endforeach
  test('usb_e2e_linedev', test_usb_emu, env : e2e_envs['linedev'], timeout : 600,
    depends : [patchline_exe, broken_host, reset_host, info_host, plb_linedev])
  test('usb_e2e_rp2040js', test_usb_emu, env : e2e_envs['emu'], timeout : 900,
    depends : [patchline_exe, broken_host, reset_host, info_host] + fw_targets)
endif

test('panel', executable('test_panel', 'test_panel.c', '../firmware/core/panel.c', include_directories : fw_inc,
  dependencies : [cmocka_dep]))

# The board image: the UF2 writer, and the image itself in rp2040js.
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

# Sweeps on a real single-node Slurm (docs/sweep.md): munged, slurmctld and
# slurmd in a temporary directory, `sweep --emit-jobs` as an sbatch --array.
sh_prog = find_program('sh')
test('slurm_sweep', sh_prog, args : [meson.current_source_dir() / 'test_slurm.sh',
    meson.project_source_root() / 'scripts' / 'slurm-local.sh'],
  env : test_env, timeout : 600, depends : [patchline_exe], is_parallel : false)

# Public Bezier models from elsewhere (docs/models.md): the POV-Ray converter's
# own tests, and patchline's silhouettes against POV-Ray's tessellated renders
# (skips, exit 77, without povray or povray-examples).
python3_prog = find_program('python3', required : false)
if python3_prog.found()
  test('models_pov2bpt', python3_prog, args : [meson.current_source_dir() / 'test_pov2bpt.py'],
    env : test_env, timeout : 120, depends : [patchline_exe])
  test('models_rib2bpt', python3_prog, args : [meson.current_source_dir() / 'test_rib2bpt.py'],
    env : test_env, timeout : 120, depends : [patchline_exe])
  test('models_iou', python3_prog,
    args : [meson.current_source_dir() / 'models_iou.py', '--patchline', patchline_exe.full_path(),
            '--workdir', meson.current_build_dir() / 'models_iou'],
    env : test_env, timeout : 600, depends : [patchline_exe])
endif
# The RTL SU (hdl/su.sv, Verilated) in lockstep with rtl_model/su.c, cycle by
# cycle, on real frames and random corner cases (docs/hdl.md). Registered
# wherever verilator is installed (scripts/setup.sh installs it).
# Under the sanitizers (CI's second pass) it runs its --quick subset: the
# Verilated model is several times slower there.
if have_verilator
  test('hdl_lockstep', executable('test_hdl', 'test_hdl.c', 'su_capture.c', '../hdl/lockstep.c', link_with : ref_lib,
      dependencies : [core_dep, cmocka_dep]),
    args : get_option('b_sanitize') == 'none' ? [] : ['--quick'],
    env : test_env, timeout : 1800)
endif
if have_verilator
  # Co-simulation: sim.su=verilator in the whole pipeline, frames and counters
  # identical to the C model's (teapot and teacup at 256 x 256).
  test('hdl_cosim', executable('test_hdl_cosim', 'test_hdl_cosim.c', link_with : ref_lib,
      dependencies : [core_dep, cmocka_dep]),
    env : test_env, timeout : 1200, depends : [patchline_exe])
endif
