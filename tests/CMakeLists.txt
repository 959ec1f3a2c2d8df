include(GoogleTest)

# mannequin_add_test(<name> SOURCES <files...> LIBS <targets...> [LABEL <label>])
# A GoogleTest executable whose tests are labelled "unit" (run by make
# test-asan too) unless another LABEL is given. The sanitizer build skips
# executables of other labels.
function(mannequin_add_test name)
  cmake_parse_arguments(ARG "" "LABEL" "SOURCES;LIBS" ${ARGN})
  if(NOT ARG_LABEL)
    set(ARG_LABEL unit)
  endif()
  if(MANNEQUIN_SANITIZE AND NOT ARG_LABEL MATCHES "^(unit|api)$")
    # make test-asan runs only the unit and api labels; building the rest
    # (the accuracy check on the shipped model) there would cost CI minutes.
    return()
  endif()
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    MANNEQUIN_SOURCE_DIR="${PROJECT_SOURCE_DIR}" MANNEQUIN_BINARY_DIR="${PROJECT_BINARY_DIR}")
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/tests)
  if(MANNEQUIN_SANITIZE)
    # The test code itself under AddressSanitizer only: UBSan's checks in
    # gtest's and Eigen's inlined templates make a test file compile about
    # half again as long, and the code under test keeps both sanitizers.
    target_compile_options(${name} PRIVATE -fno-sanitize=undefined)
  endif()
  gtest_discover_tests(${name} PROPERTIES LABELS ${ARG_LABEL} DISCOVERY_TIMEOUT 60)
endfunction()

foreach(module core body kinematics poses export sketch synth eval interpret study server apps web fuzz)
  if(module STREQUAL "interpret" AND NOT TARGET mannequin_interpret)
    continue()
  endif()
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
