mannequin_add_benchmark(interpret_benchmark SOURCES interpret_benchmark.cpp LIBS mannequin::interpret)
target_compile_definitions(interpret_benchmark PRIVATE MANNEQUIN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
mannequin_add_benchmark(train_step_benchmark SOURCES train_step_benchmark.cpp LIBS mannequin::interpret mannequin::synth)
target_compile_definitions(train_step_benchmark PRIVATE MANNEQUIN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
