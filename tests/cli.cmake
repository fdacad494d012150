# Command-line, golden and viewer tests (driven through the executable, as users and CI do).
find_package(Python3 REQUIRED COMPONENTS Interpreter)
foreach(cli_case BadInput Render Capture Determinism Memory Golden Viewer)
  add_test(NAME cli.${cli_case}
           COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_cli.py $<TARGET_FILE:manylights>
                   ${CMAKE_SOURCE_DIR} ${cli_case})
  set_tests_properties(cli.${cli_case} PROPERTIES LABELS cli TIMEOUT 600)
endforeach()
foreach(graph_case Passes Docs)
  add_test(NAME cli.${graph_case}
           COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_graph.py $<TARGET_FILE:manylights>
                   ${CMAKE_SOURCE_DIR} ${graph_case})
  set_tests_properties(cli.${graph_case} PROPERTIES LABELS cli TIMEOUT 300)
endforeach()
add_test(NAME golden.suite
         COMMAND manylights golden ${CMAKE_SOURCE_DIR}/tests/golden/suite.json --out ${CMAKE_BINARY_DIR}/golden-out)
set_tests_properties(golden.suite PROPERTIES LABELS golden TIMEOUT 600)

# Python tools that need the venv of scripts/requirements.txt (made by `MANYLIGHTS_PYTHON=ON scripts/setup.sh`, which
# scripts/test.sh runs): the one guard. Started with the system python and MANYLIGHTS_VENV=<build>/venv, a script
# re-executes itself in that venv (scripts/mltools/bootstrap.py) or fails, exit status 2, with one line saying how to
# make it (not skipped).  ml_add_venv_test(NAME LABEL TIMEOUT SCRIPT [ARGS...])
set(ML_VENV ${CMAKE_BINARY_DIR}/venv)
function(ml_add_venv_test name label timeout script)
  add_test(NAME ${name} COMMAND Python3::Interpreter ${script} ${ARGN})
  set_tests_properties(${name} PROPERTIES LABELS ${label} TIMEOUT ${timeout} ENVIRONMENT "MANYLIGHTS_VENV=${ML_VENV}")
endfunction()

# Ground-truth consistency: our direct light against an independent Mitsuba 3 reference (scripts/reference.py).
ml_add_venv_test(refcheck.direct reference 300 ${CMAKE_CURRENT_SOURCE_DIR}/refcheck/test_direct_consistency.py
                 $<TARGET_FILE:manylights> ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/refcheck-out/direct)
# The media converter (media-export -> .vol + media.json -> reference.py's Mitsuba medium) on grids of known values.
ml_add_venv_test(refcheck.media_export reference 180 ${CMAKE_CURRENT_SOURCE_DIR}/refcheck/test_media_export.py
                 $<TARGET_FILE:manylights> ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/refcheck-out/media_export)

# The indirect-light benchmark (scripts/bench_indirect.py) in its --quick mode: tiny images, few VPLs, one timed
# frame; checks that the benchmark runs end to end (its numbers mean little).
ml_add_venv_test(cli.BenchIndirectQuick cli 120 ${CMAKE_SOURCE_DIR}/scripts/bench_indirect.py --quick --size 24x24
                 --exe $<TARGET_FILE:manylights> -o ${CMAKE_BINARY_DIR}/bench-out/indirect-quick)

# The SSBC benchmark (scripts/bench_ssbc.py) in its --quick mode: 32x32, few VPLs, one timed frame per
# configuration (a few seconds); checks that the benchmark runs end to end, not its numbers.
ml_add_venv_test(cli.BenchSsbcQuick cli 60 ${CMAKE_SOURCE_DIR}/scripts/bench_ssbc.py --quick
                 --exe $<TARGET_FILE:manylights> -o ${CMAKE_BINARY_DIR}/bench-out/ssbc-quick)

# The gather's speed-ups at 48x48 (scripts/bench_gather.py --quick): the benchmark runs, and fails if exact culling
# changed the image.
ml_add_venv_test(cli.BenchGatherQuick cli 120 ${CMAKE_SOURCE_DIR}/scripts/bench_gather.py --quick
                 --exe $<TARGET_FILE:manylights> -o ${CMAKE_BINARY_DIR}/bench-out/gather-quick)
# The whole frame against the brute-force one and the Mitsuba reference (scripts/bench_frame.py --quick, 128x128).
ml_add_venv_test(cli.BenchFrameQuick cli 120 ${CMAKE_SOURCE_DIR}/scripts/bench_frame.py --quick
                 --exe $<TARGET_FILE:manylights> -o ${CMAKE_BINARY_DIR}/bench-out/frame-quick)
ml_add_venv_test(cli.BenchMicroQuick cli 120 ${CMAKE_SOURCE_DIR}/scripts/bench_micro.py --quick
                 --exe $<TARGET_FILE:manylights> -o ${CMAKE_BINARY_DIR}/bench-out/micro-quick)
# Frame cost by kind of motion (scripts/bench_motion.py --quick) and temporal stability of the VPLs under a moving
# light (scripts/report_temporal.py --quick): both run end to end on tiny sequences.
ml_add_venv_test(cli.BenchMotionQuick cli 120 ${CMAKE_SOURCE_DIR}/scripts/bench_motion.py --quick
                 --exe $<TARGET_FILE:manylights> -o ${CMAKE_BINARY_DIR}/bench-out/motion-quick)
ml_add_venv_test(cli.ReportTemporalQuick cli 120 ${CMAKE_SOURCE_DIR}/scripts/report_temporal.py --quick
                 --exe $<TARGET_FILE:manylights> -o ${CMAKE_BINARY_DIR}/bench-out/temporal-quick)

# The Python tooling package scripts/mltools (size parser, tables, exit codes, the pass order from `manylights passes`,
# the venv bootstrap of every script): standard library only, no venv, no renderer.
add_test(NAME cli.Mltools COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_mltools.py)
set_tests_properties(cli.Mltools PROPERTIES LABELS cli TIMEOUT 60)
# Every scripts/NAME.py --help, started with the system python, finds the venv itself.
ml_add_venv_test(cli.ScriptsHelp cli 120 ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_mltools.py ScriptsHelp)

# The GPU benchmark's one command (scripts/bench_gpu.py --quick: its four benchmarks' smoke tests, one report).
ml_add_venv_test(cli.BenchGpuQuick cli 300 ${CMAKE_SOURCE_DIR}/scripts/bench_gpu.py --quick
                 --exe $<TARGET_FILE:manylights> -o ${CMAKE_BINARY_DIR}/bench-out/gpu-quick)
