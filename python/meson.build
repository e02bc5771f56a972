# pip install . (python_package): the package's sources beside the library
# that lib/meson.build installs into the same folder.
py.install_sources(files('khsph/__init__.py', 'khsph/_lib.py', 'khsph/core.py',
                         'khsph/plot.py'),
  subdir : 'khsph')
