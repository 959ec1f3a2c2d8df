file(GLOB BODY_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
mannequin_add_test(body_test SOURCES ${BODY_TESTS} LIBS mannequin::body)
