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

# Ground-truth consistency: our direct light against an independent Mitsuba 3 reference (scripts/reference.py).
# Needs the venv that `MANYLIGHTS_PYTHON=ON scripts/setup.sh` creates (scripts/test.sh sets it); without it the test
# fails with that advice instead of being skipped.
set(ML_VENV_PYTHON ${CMAKE_BINARY_DIR}/venv/bin/python)
add_test(NAME refcheck.direct
         COMMAND sh -c "if [ ! -x \"$0\" ]; then echo \"refcheck.direct: no Python venv ($0); run scripts/test.sh or MANYLIGHTS_PYTHON=ON scripts/setup.sh with BUILD_DIR=${CMAKE_BINARY_DIR}\" >&2; exit 1; fi; exec \"$0\" \"$@\""
                 ${ML_VENV_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/refcheck/test_direct_consistency.py
                 $<TARGET_FILE:manylights> ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/refcheck-out/direct)
set_tests_properties(refcheck.direct PROPERTIES LABELS reference TIMEOUT 300)

# The indirect-light benchmark (scripts/bench_indirect.py) in its --quick mode: tiny images, few VPLs, one timed
# frame; checks that the benchmark runs end to end (its numbers mean little). Needs the same venv as refcheck.direct.
add_test(NAME cli.BenchIndirectQuick
         COMMAND sh -c "if [ ! -x \"$0\" ]; then echo \"cli.BenchIndirectQuick: no Python venv ($0); run scripts/test.sh or MANYLIGHTS_PYTHON=ON scripts/setup.sh with BUILD_DIR=${CMAKE_BINARY_DIR}\" >&2; exit 1; fi; exec \"$0\" \"$@\""
                 ${ML_VENV_PYTHON} ${CMAKE_SOURCE_DIR}/scripts/bench_indirect.py --quick --size 24x24
                 --exe $<TARGET_FILE:manylights> -o ${CMAKE_BINARY_DIR}/bench-out/indirect-quick)
set_tests_properties(cli.BenchIndirectQuick PROPERTIES LABELS cli TIMEOUT 120)

# The SSBC benchmark (scripts/bench_ssbc.py) in its --quick mode: 32x32, few VPLs, one timed frame per
# configuration (a few seconds); checks that the benchmark runs end to end, not its numbers. Same venv as above.
add_test(NAME cli.BenchSsbcQuick
         COMMAND sh -c "if [ ! -x \"$0\" ]; then echo \"cli.BenchSsbcQuick: no Python venv ($0); run scripts/test.sh or MANYLIGHTS_PYTHON=ON scripts/setup.sh with BUILD_DIR=${CMAKE_BINARY_DIR}\" >&2; exit 1; fi; exec \"$0\" \"$@\""
                 ${ML_VENV_PYTHON} ${CMAKE_SOURCE_DIR}/scripts/bench_ssbc.py --quick
                 --exe $<TARGET_FILE:manylights> -o ${CMAKE_BINARY_DIR}/bench-out/ssbc-quick)
set_tests_properties(cli.BenchSsbcQuick PROPERTIES LABELS cli TIMEOUT 60)
