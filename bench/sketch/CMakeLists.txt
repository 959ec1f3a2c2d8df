mannequin_add_benchmark(sketch_benchmark SOURCES raster_benchmark.cpp LIBS mannequin::sketch)
