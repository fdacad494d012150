# Command-line, golden and viewer tests (driven through the executable, as users and CI do).
find_package(Python3 REQUIRED COMPONENTS Interpreter)
foreach(cli_case BadInput Render Capture Golden Viewer)
  add_test(NAME cli.${cli_case}
           COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_cli.py $<TARGET_FILE:manylights>
                   ${CMAKE_SOURCE_DIR} ${cli_case})
  set_tests_properties(cli.${cli_case} PROPERTIES LABELS cli TIMEOUT 600)
endforeach()
add_test(NAME golden.suite
         COMMAND manylights golden ${CMAKE_SOURCE_DIR}/tests/golden/suite.json --out ${CMAKE_BINARY_DIR}/golden-out)
set_tests_properties(golden.suite PROPERTIES LABELS golden TIMEOUT 600)
