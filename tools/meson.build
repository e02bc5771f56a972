# The tools link the public library only (plus inih for case files).
tools_common = static_library('khsph_tools_common', 'common.c',
  dependencies : [khsph_dep, inih_dep, m_dep])
tools_dep = declare_dependency(link_with : tools_common,
  dependencies : [khsph_dep, inih_dep, m_dep])

khsph_run = executable('khsph-run', 'khsph_run.c', dependencies : tools_dep, install : true)
khsph_amplitude = executable('khsph-amplitude', 'khsph_amplitude.c', dependencies : tools_dep,
  install : true)
khsph_dump = executable('khsph-dump', 'khsph_dump.c', dependencies : tools_dep, install : true)
