# Hardware block models (fixed point, no host I/O): one static library.
rtl_inc = include_directories('.')
# link.c takes the message sizes from the protocol header (proto_inc, include/).
rtl_lib = static_library('patchline_rtl',
  files('fx.c', 'mem.c', 'ps.c', 'su.c', 'sg.c', 'zb.c', 'zb_shade.c', 'zb_vis.c', 'lo.c', 'link.c', 'pipeline.c', 'top.c', 'rtl_config.c', 'aa.c'),
  include_directories : [rtl_inc, proto_inc])
rtl_dep = declare_dependency(link_with : rtl_lib, include_directories : rtl_inc)
