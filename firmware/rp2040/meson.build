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
srcs = ['startup.c', 'board.c', 'usbd.c', 'st7789.c', 'serial.c',
  '../core/plb.c', '../core/rld565.c', '../core/panel.c']
incs = include_directories('../../include', '../core')
cargs = ['-DPLB_PANEL_W=' + panel[0], '-DPLB_PANEL_H=' + panel[1]]
objcopy = find_program('arm-none-eabi-objcopy')

# The SRAM image (patchline-board): loaded into SRAM and run there.
ld = meson.current_source_dir() / 'rp2040_sram.ld'
elf = executable('patchline-board', srcs,
  include_directories : incs, c_args : cargs,
  link_args : ['-T' + ld, '-Wl,-Map=patchline-board.map', '-lgcc'],
  link_depends : ld,
  name_suffix : 'elf')
custom_target('patchline-board.bin',
  input : elf, output : 'patchline-board.bin',
  command : [objcopy, '-O', 'binary', '@INPUT@', '@OUTPUT@'],
  build_by_default : true)

# The flash image (patchline-board-flash): boot2 for the W25Q080 with the
# bootrom's checksum (boot2crc, a native tool), then the image in place.
add_languages('c', native : true)
boot2crc = executable('boot2crc', '../tools/boot2crc.c', native : true)
boot2_ld = meson.current_source_dir() / 'boot2.ld'
boot2_elf = executable('boot2', 'boot2_w25q080.S',
  link_args : ['-T' + boot2_ld, '-nostartfiles'],
  link_depends : boot2_ld,
  name_suffix : 'elf')
boot2_bin = custom_target('boot2.bin',
  input : boot2_elf, output : 'boot2.bin',
  command : [objcopy, '-O', 'binary', '@INPUT@', '@OUTPUT@'])
boot2_blob = custom_target('boot2_blob.S',
  input : boot2_bin, output : 'boot2_blob.S',
  command : [boot2crc, '@INPUT@', '@OUTPUT@'])
flash_ld = meson.current_source_dir() / 'rp2040_flash.ld'
flash_elf = executable('patchline-board-flash', srcs, boot2_blob,
  include_directories : incs, c_args : cargs,
  link_args : ['-T' + flash_ld, '-Wl,-Map=patchline-board-flash.map', '-lgcc'],
  link_depends : flash_ld,
  name_suffix : 'elf')
custom_target('patchline-board-flash.bin',
  input : flash_elf, output : 'patchline-board-flash.bin',
  command : [objcopy, '-O', 'binary', '@INPUT@', '@OUTPUT@'],
  build_by_default : true)
