file(GLOB SKETCH_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
list(FILTER SKETCH_TESTS EXCLUDE REGEX "/trace_test\\.cpp$")
mannequin_add_test(sketch_test SOURCES ${SKETCH_TESTS} LIBS mannequin::sketch)
# Tracing PNGs and JPEGs: draws hand-built and synthetic sketches with
# Cairo (and encodes them with libjpeg), traces them back and compares.
mannequin_add_test(sketch_trace_test SOURCES trace_test.cpp
                   LIBS mannequin::sketch mannequin::synth PkgConfig::CAIRO JPEG::JPEG)
