# Fuzz targets (docs/fuzzing.md). Each target_<name>.cpp is built
#  - always, with replay_main.cpp, as the test fuzz.<name>: the target over
#    its seed corpus (corpus/<name>/) and every crash found so far
#    (regressions/<name>/), under the sanitizers too in make test-asan;
#  - with MANNEQUIN_FUZZ=ON (clang, `make fuzz`), linked with libFuzzer as
#    bin/fuzz_<name>.
set(MANNEQUIN_FUZZ_TARGETS svg sketch_json pose_json api_bodies)

function(mannequin_fuzz_target name)
  set(libs mannequin::sketch mannequin::export nlohmann_json::nlohmann_json)
  if(name STREQUAL "api_bodies")
    list(APPEND libs mannequin_server_requests mannequin::study)
  endif()
  if(MANNEQUIN_FUZZ)
    set(exe fuzz_${name})
    add_executable(${exe} fuzz_${name}.cpp)
    target_link_options(${exe} PRIVATE -fsanitize=fuzzer)
  else()
    set(exe fuzz_${name}_replay)
    add_executable(${exe} fuzz_${name}.cpp replay_main.cpp)
    set_target_properties(${exe} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
    set(inputs ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
      list(APPEND inputs ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
    endif()
    add_test(NAME fuzz.${name} COMMAND ${exe} ${inputs})
    set_tests_properties(fuzz.${name} PROPERTIES LABELS unit TIMEOUT 300)
  endif()
  target_link_libraries(${exe} PRIVATE ${libs})
  target_include_directories(${exe} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/src/server)
endfunction()

foreach(name ${MANNEQUIN_FUZZ_TARGETS})
  mannequin_fuzz_target(${name})
endforeach()
