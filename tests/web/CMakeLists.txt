# End-to-end test of the web app in headless Chromium (label "e2e"):
#   web_build  builds the front end into <build>/web (scripts/build-web.sh; a
#              no-op when `make build` already did)
#   web_e2e    tests/web/e2e.mjs: starts `mannequin serve` on a free port and
#              drives Debian's /usr/bin/chromium with playwright-core (from
#              web/node_modules; no browser is downloaded) through drawing a
#              figure, IK/FK edits, undo, exports (the GLB through the Khronos
#              glTF validator in tools/node), session files, a stopped server
#              and a tablet layout. Screenshots and downloads go to
#              <build>/test-artifacts/web.
#   web_study_e2e  tests/web/study.mjs: study mode against `mannequin serve
#              --study-db` (a database in a temporary folder): one task per
#              mode through a flaky network and a reload, then the stored
#              sessions, `mannequin study report` and `study replay`.
#              Screenshots go to <build>/test-artifacts/web-study.
find_program(MANNEQUIN_NODE_EXECUTABLE node)
if(NOT MANNEQUIN_NODE_EXECUTABLE OR NOT TARGET mannequin_server OR NOT TARGET mannequin_interpret)
  message(STATUS "web: node, the server or the interpreter is missing; the end-to-end test is not registered")
  return()
endif()

set(_web_out ${PROJECT_BINARY_DIR}/web)
add_test(NAME web_build
         COMMAND bash ${PROJECT_SOURCE_DIR}/scripts/build-web.sh ${_web_out} ${PROJECT_BINARY_DIR}/wasm)
set_tests_properties(web_build PROPERTIES
  FIXTURES_SETUP web_app
  FIXTURES_REQUIRED kinematics_wasm
  LABELS e2e
  TIMEOUT 900
  RESOURCE_LOCK kinematics_wasm_dir)

add_test(NAME web_e2e
         COMMAND ${MANNEQUIN_NODE_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/e2e.mjs
                 --bin $<TARGET_FILE:mannequin>
                 --web ${_web_out}
                 --model ${PROJECT_SOURCE_DIR}/models/interpreter.pt
                 --artifacts ${PROJECT_BINARY_DIR}/test-artifacts/web)
set_tests_properties(web_e2e PROPERTIES
  FIXTURES_REQUIRED web_app
  LABELS e2e
  TIMEOUT 900
  PROCESSORS 2)

add_test(NAME web_study_e2e
         COMMAND ${MANNEQUIN_NODE_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/study.mjs
                 --bin $<TARGET_FILE:mannequin>
                 --web ${_web_out}
                 --model ${PROJECT_SOURCE_DIR}/models/interpreter.pt
                 --artifacts ${PROJECT_BINARY_DIR}/test-artifacts/web-study)
set_tests_properties(web_study_e2e PROPERTIES
  FIXTURES_REQUIRED web_app
  LABELS e2e
  TIMEOUT 900
  PROCESSORS 2)
