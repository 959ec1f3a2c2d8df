mannequin_add_benchmark(interpret_benchmark SOURCES interpret_benchmark.cpp LIBS mannequin::interpret)
target_compile_definitions(interpret_benchmark PRIVATE MANNEQUIN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
