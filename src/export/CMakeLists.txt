# export: pose JSON, GLB, BVH and PNG previews of a posed mannequin.
file(GLOB EXPORT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(mannequin_export STATIC ${EXPORT_SOURCES})
add_library(mannequin::export ALIAS mannequin_export)
target_link_libraries(mannequin_export PUBLIC mannequin::body nlohmann_json::nlohmann_json
                                       PRIVATE PkgConfig::CAIRO)
