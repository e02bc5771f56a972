khi_growth = executable('khi_growth', 'khi_growth.c', dependencies : khsph_dep)
list_params = executable('list_params', 'list_params.c', dependencies : khsph_dep)
quickstart = executable('quickstart', 'quickstart.c', dependencies : khsph_dep)

# meson install: the example case files, for khsph-run
install_subdir('cases', install_dir : get_option('datadir') / 'khsph')
