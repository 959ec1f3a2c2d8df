# The command-line tool: thin commands over the library modules.
file(GLOB MANNEQUIN_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
if(NOT TARGET mannequin_interpret)
  # train, infer and eval need the interpret module.
  list(FILTER MANNEQUIN_CLI_SOURCES EXCLUDE REGEX "/(train|infer|eval)\\.cpp$")
endif()
if(NOT TARGET mannequin_server)
  list(FILTER MANNEQUIN_CLI_SOURCES EXCLUDE REGEX "/serve\\.cpp$")
endif()
if(MANNEQUIN_CLI_SOURCES)
  add_executable(mannequin ${MANNEQUIN_CLI_SOURCES})
  target_link_libraries(mannequin PRIVATE CLI11::CLI11)
  # The shipped model, found from any working directory.
  target_compile_definitions(mannequin PRIVATE MANNEQUIN_DEFAULT_MODEL="${PROJECT_SOURCE_DIR}/models/interpreter.pt"
                                               # The front end `serve` shows, as the build makes it.
                                               MANNEQUIN_DEFAULT_WEB_DIR="${PROJECT_BINARY_DIR}/web")
  foreach(lib mannequin_body mannequin_kinematics mannequin_poses mannequin_export mannequin_sketch
              mannequin_synth mannequin_eval mannequin_interpret mannequin_study mannequin_server)
    if(TARGET ${lib})
      target_link_libraries(mannequin PRIVATE ${lib})
    endif()
  endforeach()
  if(TARGET mannequin_interpret)
    # `study replay` interprets again; without libtorch it says it cannot.
    target_compile_definitions(mannequin PRIVATE MANNEQUIN_HAS_INTERPRET=1)
  endif()
endif()
