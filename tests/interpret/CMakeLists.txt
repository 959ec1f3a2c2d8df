mannequin_add_test(interpret_test SOURCES network_test.cpp interpreter_test.cpp joint_lifter_test.cpp
                                          pose_refiner_test.cpp evaluation_test.cpp
                   LIBS mannequin::interpret)
# The shipped model against its accuracy thresholds on the held-out-style split.
mannequin_add_test(interpret_accuracy_test SOURCES accuracy_test.cpp LIBS mannequin::interpret LABEL accuracy)
