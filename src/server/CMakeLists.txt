# server: the HTTP API and the static front end.
#
# mannequin_server_requests reads and checks what a client sends (bodies,
# query parameters) and makes the export files; it needs no libtorch, so the
# fuzz and sanitizer builds always have it (tests/fuzz).
add_library(mannequin_server_requests STATIC requests.cpp)
target_link_libraries(mannequin_server_requests
  PUBLIC mannequin::core mannequin::sketch nlohmann_json::nlohmann_json
  PRIVATE mannequin::export)

# The server itself needs the interpreter, so it is left out of builds
# without libtorch.
if(NOT TARGET mannequin_interpret)
  return()
endif()
# cpp-httplib is Debian's libcpp-httplib-dev, a compiled library: use its
# pkg-config flags (OpenSSL, zlib, brotli on) so our view of its structs
# matches its build. GLOBAL: the tests' HTTP client links it too.
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET GLOBAL cpp-httplib)
add_library(mannequin_server STATIC server.cpp api.cpp stop_signal.cpp)
add_library(mannequin::server ALIAS mannequin_server)
target_link_libraries(mannequin_server
  PUBLIC mannequin::core
  PRIVATE mannequin_server_requests mannequin::interpret mannequin::export mannequin::sketch mannequin::study
          nlohmann_json::nlohmann_json PkgConfig::HTTPLIB)
target_compile_definitions(mannequin_server PRIVATE MANNEQUIN_VERSION="${PROJECT_VERSION}")
