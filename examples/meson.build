executable('khi_growth', 'khi_growth.c', dependencies : khsph_dep)
