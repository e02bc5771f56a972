# The version is written once, in include/khsph.h; scripts/version.py reads it.
project('libkhsph', 'c',
  version : run_command('scripts/version.py', 'include/khsph.h', check : true).stdout().strip(),
  license : 'MIT',
  meson_version : '>= 1.1',
  default_options : ['c_std=c11', 'warning_level=2', 'b_ndebug=if-release',
                     'buildtype=debugoptimized'])

cc = meson.get_compiler('c')

# The soname follows the header's major version (as dav1d does).
khsph_major = cc.get_define('KHSPH_VERSION_MAJOR',
  prefix : '#include "khsph.h"',
  include_directories : include_directories('include')).strip()

add_project_arguments(cc.get_supported_arguments([
  '-Wshadow', '-Wstrict-prototypes', '-Wmissing-prototypes', '-Wpointer-arith',
  '-Wcast-qual', '-Wwrite-strings', '-Wundef', '-Wvla', '-Wformat=2',
  '-Wno-unknown-pragmas', '-D_POSIX_C_SOURCE=200809L',
]), language : 'c')

m_dep = cc.find_library('m', required : false)
omp_dep = dependency('openmp', required : get_option('openmp'))
hdf5_dep = dependency('hdf5', language : 'c', required : get_option('hdf5'))
inih_dep = dependency('inih', required : get_option('tools'))

inc = include_directories('include')

subdir('lib')
subdir('examples')
subdir('bench')
if get_option('tools').allowed() and hdf5_dep.found() and inih_dep.found()
  subdir('tools')
endif
if get_option('tests')
  subdir('tests')
endif
