khsph_sources = files(
  'cells.c',        # cell list (neighbour search)
  'diagnostics.c',  # amplitude, energies, momentum
  'forces.c',       # pair passes: density, colour, curvature, forces, XSPH
  'growth.c',       # amplitude history, stop rules, measured growth rate
  'integrator.c',   # predictor-corrector, time step, failure checks
  'kernel.c',       # kernel set-up
  'params.c',       # parameter table
  'scene.c',        # KHI set-up and caller-supplied particles
  'shear_layer.c',  # linear theory of a finite-thickness shear layer
  'snapshot.c',     # snapshots: HDF5 files, XDMF sidecars
  'system.c',       # handle, errors, queries, fields
  'theory.c',       # linear theory and growth-rate fits
)

khsph_deps = [m_dep, omp_dep, hdf5_dep]

# -fno-math-errno: the library never reads errno after a math call, and with
# errno sqrt() needs a branch that keeps the kernel loop out of SIMD lanes.
# Results are unchanged (sqrt stays correctly rounded).
lib_c_args = cc.get_supported_arguments('-fno-math-errno')
if hdf5_dep.found()
  lib_c_args += ['-DKHSPH_HAVE_HDF5']
endif

# Internal static library: the unit tests link it to reach khsph__* symbols.
khsph_internal = static_library('khsph_internal', khsph_sources,
  include_directories : inc,
  c_args : lib_c_args,
  dependencies : khsph_deps,
  pic : true,
  gnu_symbol_visibility : 'hidden')

if python_package
  # pip install .: one unversioned file inside the khsph package, found by the
  # package itself (importlib.resources), never by the system's loader
  py = import('python').find_installation(pure : false)
  khsph_lib = shared_library('khsph',
    link_whole : khsph_internal,
    dependencies : khsph_deps,
    gnu_symbol_visibility : 'hidden',
    install : true,
    install_dir : py.get_install_dir() / 'khsph')
else
  khsph_lib = shared_library('khsph',
    link_whole : khsph_internal,
    dependencies : khsph_deps,
    version : meson.project_version(),
    soversion : khsph_major,
    gnu_symbol_visibility : 'hidden',
    install : true)
endif

khsph_dep = declare_dependency(link_with : khsph_lib, include_directories : inc)
khsph_internal_dep = declare_dependency(link_with : khsph_internal,
  include_directories : [inc, include_directories('.')],
  dependencies : khsph_deps)

if not python_package
  install_headers('../include/khsph.h')
  pkg = import('pkgconfig')
  pkg.generate(khsph_lib, name : 'khsph',
    description : 'SPH Kelvin-Helmholtz instability library')
endif
