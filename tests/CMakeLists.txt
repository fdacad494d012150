find_package(GTest REQUIRED)
include(GoogleTest)

# Unit tests: CPU only, closed forms, parsing and error paths.
file(GLOB ML_UNIT_TEST_SOURCES CONFIGURE_DEPENDS unit/*.cpp)
if(ML_UNIT_TEST_SOURCES)
add_executable(ml_unit_tests ${ML_UNIT_TEST_SOURCES})
target_compile_options(ml_unit_tests PRIVATE ${ML_WARNINGS})
target_link_libraries(ml_unit_tests PRIVATE ml_render GTest::gtest_main)
target_compile_definitions(ml_unit_tests PRIVATE
  ML_SOURCE_DIR="${CMAKE_SOURCE_DIR}" ML_ASSETS_DIR="${CMAKE_SOURCE_DIR}/../shared/assets")
# Capture script and golden suite parsing are app code outside every library; their unit tests build them in.
target_sources(ml_unit_tests PRIVATE ${CMAKE_SOURCE_DIR}/app/CaptureScript.cpp ${CMAKE_SOURCE_DIR}/app/GoldenSuite.cpp)
target_include_directories(ml_unit_tests PRIVATE ${CMAKE_SOURCE_DIR}/app)
gtest_discover_tests(ml_unit_tests PROPERTIES LABELS unit DISCOVERY_TIMEOUT 60)
endif()

# GPU tests: small GPU-vs-CPU checks of each pass on a headless context (GL debug output on, errors fail).
file(GLOB ML_GPU_TEST_SOURCES CONFIGURE_DEPENDS gpu/*.cpp)
if(ML_GPU_TEST_SOURCES AND TARGET ml_render)
  add_executable(ml_gpu_tests ${ML_GPU_TEST_SOURCES})
  target_compile_options(ml_gpu_tests PRIVATE ${ML_WARNINGS})
  target_link_libraries(ml_gpu_tests PRIVATE ml_render GTest::gtest_main)
  target_compile_definitions(ml_gpu_tests PRIVATE
    ML_SOURCE_DIR="${CMAKE_SOURCE_DIR}" ML_ASSETS_DIR="${CMAKE_SOURCE_DIR}/../shared/assets")
  gtest_discover_tests(ml_gpu_tests PROPERTIES LABELS gpu DISCOVERY_TIMEOUT 60)
endif()

if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/cli.cmake")
  include("${CMAKE_CURRENT_SOURCE_DIR}/cli.cmake")
endif()

# Strict JSON at the edges (overflowing numbers, repeated keys) through every command that reads JSON.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME cli.StrictJson
         COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_strict_json.py $<TARGET_FILE:manylights>
                 ${CMAKE_SOURCE_DIR})
set_tests_properties(cli.StrictJson PROPERTIES LABELS cli TIMEOUT 120)

# Golden references per GL backend: a backend without a reference folder is refused with exit 2 and one line.
add_test(NAME cli.GoldenBackend
         COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_golden_backend.py $<TARGET_FILE:manylights>
                 ${CMAKE_SOURCE_DIR})
set_tests_properties(cli.GoldenBackend PROPERTIES LABELS cli TIMEOUT 300)

# Every setting at its limits and scene values at their extremes (tests/cli/test_limits.py): exit 0 with every EXR
# channel finite, exit 2 naming the setting, or (settings that size GPU memory) exit 1 saying the frame does not fit.
# The tables land in <build>/limits-out/limits_*.md.
foreach(limits_case Settings SceneValues)
  ml_add_venv_test(limits.${limits_case} limits 3000 ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_limits.py
                   $<TARGET_FILE:manylights> ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/limits-out ${limits_case})
endforeach()

# A generated 5-million-triangle scene loads and renders at 256x256 (scripts/bench_memory.py; peak RSS printed,
# at most 8 GiB). Run the script with its default counts for the scaling table.
add_test(NAME memory.Scene5M
         COMMAND Python3::Interpreter ${CMAKE_SOURCE_DIR}/scripts/bench_memory.py -o ${CMAKE_BINARY_DIR}/memory-out
                 --exe $<TARGET_FILE:manylights> --triangles 5000000 --max-rss-gib 8)
set_tests_properties(memory.Scene5M PROPERTIES LABELS memory TIMEOUT 900)
