mannequin_add_test(eval_test SOURCES metrics_test.cpp LIBS mannequin::eval)
