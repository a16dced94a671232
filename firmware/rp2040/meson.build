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

# The flash image's boot2 for the W25Q080 with the bootrom's checksum
# (boot2crc, a native tool).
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

# The two images, each an ELF and its raw .bin:
#   patchline-board        loaded into SRAM and run there;
#   patchline-board-flash  boot2 first, then the image in place in flash.
foreach img : [['patchline-board', 'rp2040_sram.ld', []],
               ['patchline-board-flash', 'rp2040_flash.ld', [boot2_blob]]]
  img_ld = meson.current_source_dir() / img[1]
  img_elf = executable(img[0], srcs, img[2],
    include_directories : incs, c_args : cargs,
    link_args : ['-T' + img_ld, '-Wl,-Map=' + img[0] + '.map', '-lgcc'],
    link_depends : img_ld,
    name_suffix : 'elf')
  custom_target(img[0] + '.bin',
    input : img_elf, output : img[0] + '.bin',
    command : [objcopy, '-O', 'binary', '@INPUT@', '@OUTPUT@'],
    build_by_default : true)
endforeach
