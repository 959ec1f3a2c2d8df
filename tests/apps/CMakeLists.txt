# End-to-end checks of the command-line tool, run as a user would.
add_test(NAME cli.commands COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:mannequin>)
set_tests_properties(cli.commands PROPERTIES LABELS "cli")
if(TARGET mannequin_interpret)
  add_test(NAME cli.interpret COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/interpret_cli_test.sh $<TARGET_FILE:mannequin>)
  set_tests_properties(cli.interpret PROPERTIES LABELS "cli")
endif()
