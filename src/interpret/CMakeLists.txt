# interpret: the only module that links libtorch (networks, training, inference, fitting).
file(GLOB INTERPRET_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(mannequin_interpret STATIC ${INTERPRET_SOURCES})
add_library(mannequin::interpret ALIAS mannequin_interpret)
target_link_libraries(mannequin_interpret PUBLIC mannequin::body mannequin::kinematics mannequin::sketch mannequin::eval
                                                 mannequin::synth ${TORCH_LIBRARIES}
                                          PRIVATE PkgConfig::CAIRO)
# Torch's headers are not ours to warn about.
target_compile_options(mannequin_interpret PRIVATE -Wno-unused-parameter)
