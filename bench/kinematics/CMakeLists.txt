mannequin_add_benchmark(ik_benchmark SOURCES ik_benchmark.cpp LIBS mannequin::kinematics)
