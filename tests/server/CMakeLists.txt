# The HTTP server, in-process on an ephemeral port with the shipped model,
# and `mannequin serve` run as a user would (label api).
if(NOT TARGET mannequin_server)
  return()
endif()
mannequin_add_test(server_test SOURCES server_test.cpp
  LIBS mannequin::server mannequin::interpret mannequin::synth mannequin::export mannequin::sketch PkgConfig::HTTPLIB
  LABEL api)
if(TARGET mannequin)
  add_test(NAME server.serve_command
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/serve_test.sh $<TARGET_FILE:mannequin>
                   ${PROJECT_SOURCE_DIR}/models/interpreter.pt)
  set_tests_properties(server.serve_command PROPERTIES LABELS "api" TIMEOUT 180)
endif()
if(TARGET mannequin)
  # The bad-input suite against `mannequin serve` in its own process.
  mannequin_add_test(server_bad_input_test SOURCES bad_input_suite_test.cpp LIBS nlohmann_json::nlohmann_json
                     LABEL api)
  target_compile_definitions(server_bad_input_test PRIVATE MANNEQUIN_CLI="$<TARGET_FILE:mannequin>")
  add_dependencies(server_bad_input_test mannequin)
endif()
