cmake_minimum_required(VERSION 3.22)
project(mannequin VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(MANNEQUIN_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(MANNEQUIN_BUILD_TESTS "Build the tests" ON)
option(MANNEQUIN_BUILD_BENCH "Build the benchmarks" ON)
# Off: no interpret module. The sanitizer build keeps it (Debian's libtorch
# is not instrumented, our code around it is); the fuzz build turns it off.
option(MANNEQUIN_WITH_TORCH "Build the interpret module (libtorch)" ON)
# `make fuzz`: clang, every library instrumented for libFuzzer + ASan + UBSan,
# and only the fuzz targets (tests/fuzz) built; no libtorch.
option(MANNEQUIN_FUZZ "Build the libFuzzer targets (clang)" OFF)
if(MANNEQUIN_FUZZ)
  set(MANNEQUIN_WITH_TORCH OFF)
endif()

# Compile through ccache where it is installed (scripts/install-deps.sh
# installs it), so a rebuild of unchanged sources, such as a second clean
# clone on the same machine, reads its objects from the cache instead of
# compiling libtorch's headers again. base_dir makes the paths in the
# command relative to the checkout, and nohashdir keeps the build folder's
# absolute path out of the key of -g objects, so clones in other folders
# share the cache.
option(MANNEQUIN_CCACHE "Compile through ccache when it is installed" ON)
find_program(MANNEQUIN_CCACHE_PROGRAM ccache)
if(MANNEQUIN_CCACHE AND MANNEQUIN_CCACHE_PROGRAM AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER
      ${CMAKE_COMMAND} -E env CCACHE_BASEDIR=${CMAKE_SOURCE_DIR} CCACHE_NOHASHDIR=1
      ${MANNEQUIN_CCACHE_PROGRAM})
endif()

if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

add_compile_options(-Wall -Wextra -Wpedantic)
if(MANNEQUIN_SANITIZE)
  # Build type "Sanitize" (make test-asan) adds nothing of its own: -O1
  # because the tests run the IK solver and the fitting, slow at -O0 under
  # ASan; -g1 (line tables) names file and line in a report and compiles
  # about a third faster than -g with Eigen's templates.
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined -O1 -g1)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
# JPEG photos for the tracer: libjpeg-turbo decodes, libexif reads the
# orientation.
find_package(JPEG REQUIRED)
pkg_check_modules(EXIF REQUIRED IMPORTED_TARGET libexif)
# libtorch (Debian's libtorch-dev) for the interpret module only; found here so
# its imported targets are visible to every directory that links interpret.
if(MANNEQUIN_WITH_TORCH)
  find_package(Torch REQUIRED)
endif()

# The folder of authored data (poses) the library embeds at build time.
set(MANNEQUIN_DATA_DIR ${CMAKE_SOURCE_DIR}/data)
include(${CMAKE_SOURCE_DIR}/cmake/EmbedPoseFiles.cmake)

if(MANNEQUIN_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined -g -O1)
  add_link_options(-fsanitize=address,undefined)
  add_subdirectory(src)
  add_subdirectory(tests/fuzz)
  return()
endif()

add_subdirectory(src)
add_subdirectory(apps)

if(MANNEQUIN_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

if(MANNEQUIN_BUILD_BENCH AND NOT MANNEQUIN_SANITIZE)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
