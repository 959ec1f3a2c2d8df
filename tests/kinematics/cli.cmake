# `mannequin ik` end to end (label "cli"; the checks of written files run
# under Node): a T-pose file is normalised by a no-op solve, then a wrist is
# moved with both ankles pinned and the written file is checked; bad input
# must fail with exit code 1 and a message naming the problem.
# Included by tests/kinematics/CMakeLists.txt.
if(NOT TARGET mannequin OR NOT TARGET mannequin_export)
  return()
endif()
find_program(MANNEQUIN_NODE node)

set(IK_CLI_DIR ${PROJECT_BINARY_DIR}/tests/ik_cli)
set(IK_CLI_START ${IK_CLI_DIR}/start.json)
set(IK_CLI_OUT ${IK_CLI_DIR}/out.json)
# A CMake script, named so that the *.cmake glob of CMakeLists.txt skips it.
set(IK_CLI_EXPECT ${CMAKE_CURRENT_LIST_DIR}/ik_cli_expect.cmake-script)
file(MAKE_DIRECTORY ${IK_CLI_DIR})

add_test(NAME kinematics_cli_start
         COMMAND $<TARGET_FILE:mannequin> ik --pose ${CMAKE_CURRENT_LIST_DIR}/ik_cli_t_pose.json
                 --goal pelvis=0,0,0 --out ${IK_CLI_START})
set_tests_properties(kinematics_cli_start PROPERTIES
  FIXTURES_SETUP kinematics_cli_start LABELS cli
  PASS_REGULAR_EXPRESSION "goal +pelvis +\\(0.000, 0.000, 0.000\\) +remaining 0.0000 m")

add_test(NAME kinematics_cli_solve
         COMMAND $<TARGET_FILE:mannequin> ik --pose ${IK_CLI_START} --goal left_wrist=0.45,0.25,0.35
                 --goal head=0,0.55,0.1 --pin left_ankle --pin right_ankle --out ${IK_CLI_OUT})
set_tests_properties(kinematics_cli_solve PROPERTIES
  FIXTURES_REQUIRED kinematics_cli_start FIXTURES_SETUP kinematics_cli_out LABELS cli
  PASS_REGULAR_EXPRESSION "goal +left_wrist .*remaining 0\\.000[0-9] m.*pin +right_ankle +moved +0\\.000[0-9] m")

if(MANNEQUIN_NODE)
  add_test(NAME kinematics_cli_check
           COMMAND ${MANNEQUIN_NODE} ${CMAKE_CURRENT_LIST_DIR}/ik_cli_check.mjs ${IK_CLI_START}
                   ${IK_CLI_OUT} left_wrist=0.45,0.25,0.35 --pin left_ankle --pin right_ankle)
  set_tests_properties(kinematics_cli_check PROPERTIES
    FIXTURES_REQUIRED kinematics_cli_out LABELS "cli;node")
endif()

function(kinematics_cli_rejects name regex)
  add_test(NAME kinematics_cli_rejects_${name}
           COMMAND ${CMAKE_COMMAND} "-DCOMMAND=$<TARGET_FILE:mannequin>;ik;${ARGN}" -DEXPECT_CODE=1
                   "-DEXPECT_REGEX=${regex}" -P ${IK_CLI_EXPECT})
  set_tests_properties(kinematics_cli_rejects_${name} PROPERTIES
    FIXTURES_REQUIRED kinematics_cli_start LABELS cli)
endfunction()
kinematics_cli_rejects(unknown_joint "error: --goal left_tentacle=0,0,0: unknown joint \"left_tentacle\""
  --pose ${IK_CLI_START} --goal left_tentacle=0,0,0 --out ${IK_CLI_DIR}/bad.json)
kinematics_cli_rejects(unknown_pin "error: --pin: unknown joint \"nose\""
  --pose ${IK_CLI_START} --goal left_wrist=0,0,0 --pin nose --out ${IK_CLI_DIR}/bad.json)
kinematics_cli_rejects(malformed_goal "error: --goal left_wrist=0.1,0.2: expected JOINT=x,y,z"
  --pose ${IK_CLI_START} --goal left_wrist=0.1,0.2 --out ${IK_CLI_DIR}/bad.json)
kinematics_cli_rejects(not_a_number "error: --goal left_wrist=a,b,c: expected JOINT=x,y,z"
  --pose ${IK_CLI_START} --goal left_wrist=a,b,c --out ${IK_CLI_DIR}/bad.json)
kinematics_cli_rejects(missing_file "error: .*missing_pose.json"
  --pose ${IK_CLI_DIR}/missing_pose.json --goal left_wrist=0,0,0 --out ${IK_CLI_DIR}/bad.json)
