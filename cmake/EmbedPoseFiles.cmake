# mannequin_embed_pose_files(<output.cpp> <namespace> <function> <folder>)
# Writes a C++ source defining
#   std::vector<std::pair<std::string_view, std::string_view>> <namespace>::<function>()
# that answers (file name, file text) for every <folder>/*.json, sorted by
# name, so authored pose files ship inside the binary. Re-runs CMake when a
# file changes.
function(mannequin_embed_pose_files output namespace function folder)
  file(GLOB files CONFIGURE_DEPENDS ${folder}/*.json)
  list(SORT files)
  file(RELATIVE_PATH from ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_LIST_FILE})
  set(content "// Generated from ${folder}/*.json by ${from}.\n")
  string(APPEND content "#include <string_view>\n#include <utility>\n#include <vector>\n")
  string(APPEND content "namespace ${namespace} {\n")
  string(APPEND content "std::vector<std::pair<std::string_view, std::string_view>> ${function}() {\n  return {\n")
  foreach(f ${files})
    file(READ ${f} text)
    get_filename_component(stem ${f} NAME)
    string(APPEND content "    {\"${stem}\", R\"MQPOSE(${text})MQPOSE\"},\n")
    set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${f})
  endforeach()
  string(APPEND content "  };\n}\n}  // namespace ${namespace}\n")
  file(CONFIGURE OUTPUT ${output} CONTENT "${content}" @ONLY)
endfunction()
