# External-tool checks of the GLB and BVH exporters under Node, label "node"
# (not "unit": they need Node and tools/node/node_modules, not ASan):
#   export_node_fixtures       write_fixtures writes GLB/BVH files and expected.json
#   export_glb_gltf_validator  Khronos glTF validator: 0 errors, 0 warnings
#   export_glb_three_loader    three.js GLTFLoader: joints and skinned mesh in the pose
#   export_bvh_three_loader    three.js BVHLoader: joint world positions within 1 mm of FK
# Without the npm packages the checks report "skipped" (exit code 77); run
# scripts/install-deps.sh to install them.
add_executable(export_write_fixtures ${CMAKE_CURRENT_LIST_DIR}/write_fixtures.cpp)
target_link_libraries(export_write_fixtures PRIVATE mannequin::export)
set_target_properties(export_write_fixtures PROPERTIES RUNTIME_OUTPUT_DIRECTORY
                                                       ${PROJECT_BINARY_DIR}/tests)

find_program(MANNEQUIN_NODE_EXECUTABLE node)
if(NOT MANNEQUIN_NODE_EXECUTABLE)
  message(STATUS "node not found: the GLB/BVH checks under Node are not registered")
else()
  set(_export_fixtures ${CMAKE_CURRENT_BINARY_DIR}/node_fixtures)
  set(_export_scripts ${CMAKE_CURRENT_LIST_DIR})

  add_test(NAME export_node_fixtures COMMAND export_write_fixtures ${_export_fixtures})
  set_tests_properties(export_node_fixtures PROPERTIES FIXTURES_SETUP export_node_files LABELS node)

  add_test(NAME export_glb_gltf_validator
           COMMAND ${MANNEQUIN_NODE_EXECUTABLE} ${_export_scripts}/validate_glb.mjs ${_export_fixtures})
  add_test(NAME export_glb_three_loader
           COMMAND ${MANNEQUIN_NODE_EXECUTABLE} ${_export_scripts}/check_glb_three.mjs
                   ${_export_fixtures}/expected.json 0.001)
  add_test(NAME export_bvh_three_loader
           COMMAND ${MANNEQUIN_NODE_EXECUTABLE} ${_export_scripts}/check_bvh.mjs
                   ${_export_fixtures}/expected.json 0.001)
  set_tests_properties(export_glb_gltf_validator export_glb_three_loader export_bvh_three_loader
                       PROPERTIES FIXTURES_REQUIRED export_node_files
                                  LABELS node
                                  SKIP_RETURN_CODE 77
                                  TIMEOUT 120
                                  ENVIRONMENT "MANNEQUIN_NODE_DIR=${PROJECT_SOURCE_DIR}/tools/node")
endif()
