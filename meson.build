# The version is written once, in include/khsph.h; scripts/version.py reads it.
project('libkhsph',
  version : run_command('scripts/version.py', 'include/khsph.h', check : true).stdout().strip(),
  license : 'MIT',
  meson_version : '>= 1.1',
  default_options : ['c_std=c11', 'warning_level=2', 'b_ndebug=if-release',
                     'buildtype=debugoptimized'])

# A missing system package stops the build with its name and its Debian package.
if not add_languages('c', required : false)
  error('no C compiler found: install one (Debian/Ubuntu: apt-get install gcc libc6-dev)')
endif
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

# dependency() itself fails with the pkg-config name only; these say what to install.
python_package = get_option('python_package')
m_dep = cc.find_library('m', required : false)
omp_dep = dependency('openmp', required : false)
if get_option('openmp').enabled() and not omp_dep.found()
  error('OpenMP not found: install a compiler with it (Debian/Ubuntu: apt-get install gcc)')
elif get_option('openmp').disabled()
  omp_dep = dependency('', required : false)
endif
hdf5_dep = get_option('hdf5').disabled() ? dependency('', required : false) : \
  dependency('hdf5', language : 'c', required : false)
if get_option('hdf5').enabled() and not hdf5_dep.found()
  error('HDF5 not found (pkg-config hdf5): install its development files ' +
        '(Debian/Ubuntu: apt-get install libhdf5-dev pkg-config)')
elif not hdf5_dep.found() and not get_option('hdf5').disabled()
  warning('HDF5 not found: snapshots, checkpoints and the tools are left out ' +
          '(Debian/Ubuntu: apt-get install libhdf5-dev pkg-config)')
endif
tools_wanted = get_option('tools').allowed() and not python_package
inih_dep = tools_wanted ? dependency('inih', required : false) : dependency('', required : false)
if get_option('tools').enabled() and not inih_dep.found()
  error('inih not found (pkg-config inih): install it (Debian/Ubuntu: apt-get install ' +
        'libinih-dev)')
endif
build_tools = tools_wanted and hdf5_dep.found() and inih_dep.found()
build_tests = get_option('tests') and not python_package

inc = include_directories('include')

subdir('lib')
if python_package
  subdir('python')
else
  subdir('examples')
  subdir('bench')
endif
if build_tools
  subdir('tools')
endif
if build_tests
  subdir('tests')
endif
