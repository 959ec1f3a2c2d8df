file(GLOB SYNTH_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
mannequin_add_test(synth_test SOURCES ${SYNTH_TESTS} LIBS mannequin::synth)
