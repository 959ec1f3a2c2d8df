mannequin_add_test(core_test SOURCES png_test.cpp LIBS mannequin::core PkgConfig::CAIRO)
