file(GLOB EXPORT_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
if(EXPORT_TESTS)
  mannequin_add_test(export_test SOURCES ${EXPORT_TESTS} LIBS mannequin::export)
endif()
# Checks by external tools under Node (gltf-validator, three's BVHLoader) live in
# *.cmake files beside this one, included here when present.
file(GLOB EXPORT_EXTRA CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(f ${EXPORT_EXTRA})
  include(${f})
endforeach()
