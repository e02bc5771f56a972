khsph_bench = executable('khsph_bench', 'khsph_bench.c', dependencies : khsph_dep)
