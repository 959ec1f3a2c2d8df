file(GLOB SKETCH_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
mannequin_add_test(sketch_test SOURCES ${SKETCH_TESTS} LIBS mannequin::sketch)
