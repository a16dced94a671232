# The display-board image for the RP2040, a cross build of its own (meson
# cannot mix machines in one build). The main build configures it into
# <builddir>/firmware-cross/ with firmware/cross/rp2040.ini and copies the
# outputs to <builddir>/firmware/ (see firmware/meson.build).
project('patchline-board', 'c',
  version : '0.1.0',
  license : 'MIT',
  meson_version : '>=1.0.0',
  default_options : ['c_std=c11', 'warning_level=3', 'buildtype=release', 'werror=true', 'b_staticpic=false'])

if not meson.is_cross_build()
  error('the board image is a cross build: meson setup --cross-file firmware/cross/rp2040.ini ...')
endif

cc = meson.get_compiler('c')
add_project_arguments(cc.get_supported_arguments([
  '-Wshadow', '-Wstrict-prototypes', '-Wmissing-prototypes', '-Wpointer-arith',
  '-Wvla', '-Wcast-qual', '-Wundef',
]), language : 'c')

panel = get_option('panel').split('x')
ld = meson.current_source_dir() / 'rp2040_sram.ld'
elf = executable('patchline-board',
  'startup.c', 'board.c', 'usbd.c', 'st7789.c', 'serial.c',
  '../core/plb.c', '../core/rld565.c', '../core/panel.c',
  include_directories : include_directories('../include', '../core'),
  c_args : ['-DPLB_PANEL_W=' + panel[0], '-DPLB_PANEL_H=' + panel[1]],
  link_args : ['-T' + ld, '-Wl,-Map=patchline-board.map', '-lgcc'],
  link_depends : ld,
  name_suffix : 'elf')

objcopy = find_program('arm-none-eabi-objcopy')
custom_target('patchline-board.bin',
  input : elf, output : 'patchline-board.bin',
  command : [objcopy, '-O', 'binary', '@INPUT@', '@OUTPUT@'],
  build_by_default : true)
