# Tests of the ./softjoint verbs that need no hardware (label tools).
#   tools_flash_dry_run   ./softjoint flash --dry-run prints the exact OpenOCD / st-flash command; bad input fails
add_test(NAME tools_flash_dry_run
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/flash_dry_run_test.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(tools_flash_dry_run PROPERTIES LABELS tools TIMEOUT 60)
