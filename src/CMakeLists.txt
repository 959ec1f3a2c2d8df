# One target per module, each in its own folder with its own CMakeLists.txt.
# The link lines show the dependency direction of the architecture:
#   core <- body <- kinematics
#   body <- sketch <- synth <- interpret
#   body <- poses, export, eval <- study <- server, apps

add_library(mannequin_core STATIC core/error.cpp core/png.cpp)
add_library(mannequin::core ALIAS mannequin_core)
target_include_directories(mannequin_core PUBLIC ${PROJECT_SOURCE_DIR}/include)
target_link_libraries(mannequin_core PRIVATE PkgConfig::CAIRO)

# Modules in dependency order; a folder without a CMakeLists.txt is skipped.
foreach(module body kinematics poses export sketch synth eval interpret study server)
  if(module STREQUAL "interpret" AND NOT MANNEQUIN_WITH_TORCH)
    continue()
  endif()
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
