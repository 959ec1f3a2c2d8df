# synth: pose and camera sampling, the vector renderer, augmentation, labels.
file(GLOB SYNTH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(mannequin_synth STATIC ${SYNTH_SOURCES})
add_library(mannequin::synth ALIAS mannequin_synth)
target_link_libraries(mannequin_synth PUBLIC mannequin::body mannequin::sketch mannequin::poses
                                             mannequin::export nlohmann_json::nlohmann_json
                                      PRIVATE PkgConfig::CAIRO)
