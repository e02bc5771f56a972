# The tools link the public library only (plus inih for case files).  Their
# shared helpers, one file per concern.
tools_common = static_library('khsph_tools_common',
  'tool.c',    # exit codes, error text, numbers
  'files.c',   # atomic text files, folders
  'json.c',    # the JSON writer of summary.json
  'csv.c',     # the strict CSV reader
  'case.c',    # INI case files
  'frames.c',  # particle data from snapshots or CSV
  dependencies : [khsph_dep, inih_dep, m_dep])
tools_dep = declare_dependency(link_with : tools_common,
  dependencies : [khsph_dep, inih_dep, m_dep])

khsph_run = executable('khsph-run', 'khsph_run.c', dependencies : tools_dep, install : true)
khsph_amplitude = executable('khsph-amplitude', 'khsph_amplitude.c', dependencies : tools_dep,
  install : true)
khsph_dump = executable('khsph-dump', 'khsph_dump.c', dependencies : tools_dep, install : true)
