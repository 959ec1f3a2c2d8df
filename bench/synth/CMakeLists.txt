mannequin_add_benchmark(synth_benchmark SOURCES synth_benchmark.cpp LIBS mannequin::synth)
