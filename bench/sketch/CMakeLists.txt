mannequin_add_benchmark(sketch_benchmark SOURCES raster_benchmark.cpp LIBS mannequin::sketch)
# Tracing photos: PNG against JPEG decoding, and the whole trace.
mannequin_add_benchmark(trace_benchmark SOURCES trace_benchmark.cpp
                        LIBS mannequin::sketch PkgConfig::CAIRO JPEG::JPEG)
