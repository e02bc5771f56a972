cmocka_dep = dependency('cmocka', required : false)
if not cmocka_dep.found()
  error('cmocka not found (pkg-config cmocka): install it (Debian/Ubuntu: apt-get install ' +
        'libcmocka-dev), or configure with -Dtests=false')
endif

# Tests run side by side on few cores; libgomp's spin-waiting threads would
# then starve each other.  Results do not depend on the wait policy.
test_env = ['CMOCKA_MESSAGE_OUTPUT=stdout', 'OMP_WAIT_POLICY=PASSIVE']

# name : [source, suite, links the internal library?]
khsph_tests = {
  'kernel' : ['test_kernel.c', 'unit', true],
  'cells' : ['test_cells.c', 'unit', true],
  'header' : ['test_header.c', 'api', false],
  'api' : ['test_api.c', 'api', false],
  'physics' : ['test_physics.c', 'physics', false],
  'theory' : ['test_theory.c', 'unit', false],
}

foreach name, t : khsph_tests
  exe = executable('test_' + name, t[0],
    dependencies : [cmocka_dep, m_dep, t[2] ? khsph_internal_dep : khsph_dep])
  test(name, exe, suite : t[1], timeout : 600, env : test_env)
endforeach

test('reference_params', find_program('reference_params.sh'),
  args : [list_params, meson.project_source_root() / 'docs' / 'reference.md'], suite : 'api',
  env : test_env)
test('readme_example', find_program('readme_example.sh'),
  args : [quickstart, meson.project_source_root() / 'README.md',
          meson.project_source_root() / 'examples' / 'quickstart.c'],
  suite : 'api', timeout : 600, env : test_env)

if get_option('tools').allowed() and hdf5_dep.found() and inih_dep.found()
  test('tools', find_program('tools_test.sh'), args : [meson.project_build_root() / 'tools',
            meson.project_source_root() / 'examples' / 'cases'],
    depends : [khsph_run, khsph_amplitude, khsph_dump],
    suite : 'tools', timeout : 600, env : test_env)
endif
