# WebAssembly tests of the kinematics module, run under Node (label "node"):
#   kinematics_wasm_build    builds the wasm module into <build>/wasm (a no-op
#                            when `make build` already did; scripts/build-wasm.sh)
#   kinematics_wasm_fixture  the native side writes inputs and results to JSON
#   kinematics_wasm_parity   wasm gives the native results within 1e-6
#   kinematics_wasm_api      the typed JS API's behaviour (limits, pins, errors)
# Included by tests/kinematics/CMakeLists.txt.
# The sanitizer build runs only the unit and API tests: nothing here.
if(MANNEQUIN_SANITIZE)
  return()
endif()
find_program(MANNEQUIN_NODE node)
find_program(MANNEQUIN_EMXX em++)
if(NOT MANNEQUIN_NODE OR NOT MANNEQUIN_EMXX)
  message(STATUS "kinematics: node or em++ not found, WebAssembly tests skipped")
  return()
endif()

set(KINEMATICS_WASM_DIR ${PROJECT_BINARY_DIR}/wasm)
set(KINEMATICS_PARITY_JSON ${PROJECT_BINARY_DIR}/tests/kinematics_wasm_fixture.json)

add_executable(kinematics_wasm_fixture ${CMAKE_CURRENT_LIST_DIR}/wasm_fixture.cpp)
target_link_libraries(kinematics_wasm_fixture PRIVATE mannequin::kinematics nlohmann_json::nlohmann_json)
set_target_properties(kinematics_wasm_fixture PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)

add_test(NAME kinematics_wasm_build
         COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/build-wasm.sh ${KINEMATICS_WASM_DIR})
set_tests_properties(kinematics_wasm_build PROPERTIES
  FIXTURES_SETUP kinematics_wasm LABELS node TIMEOUT 1800
  RESOURCE_LOCK kinematics_wasm_dir)

add_test(NAME kinematics_wasm_fixture
         COMMAND kinematics_wasm_fixture ${KINEMATICS_PARITY_JSON})
set_tests_properties(kinematics_wasm_fixture PROPERTIES FIXTURES_SETUP kinematics_native LABELS node)

add_test(NAME kinematics_wasm_parity
         COMMAND ${MANNEQUIN_NODE} ${CMAKE_CURRENT_LIST_DIR}/wasm_parity.mjs ${KINEMATICS_WASM_DIR}
                 ${KINEMATICS_PARITY_JSON})
set_tests_properties(kinematics_wasm_parity PROPERTIES
  FIXTURES_REQUIRED "kinematics_wasm;kinematics_native" LABELS node TIMEOUT 300)

add_test(NAME kinematics_wasm_api
         COMMAND ${MANNEQUIN_NODE} ${CMAKE_CURRENT_LIST_DIR}/wasm_api.mjs ${KINEMATICS_WASM_DIR})
set_tests_properties(kinematics_wasm_api PROPERTIES
  FIXTURES_REQUIRED kinematics_wasm LABELS node TIMEOUT 300)
