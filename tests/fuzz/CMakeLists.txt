# libFuzzer targets (MANYLIGHTS_FUZZ=ON, clang): one per input format. tests/fuzz/run.sh builds the seed corpora
# and runs each target for a fixed time; README "Fuzzing" says how to run them longer.
foreach(target scene capture settings gltf vdb)
  add_executable(fuzz_${target} fuzz_${target}.cpp)
  target_compile_options(fuzz_${target} PRIVATE ${ML_WARNINGS})
  target_link_libraries(fuzz_${target} PRIVATE ml_render)
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
endforeach()
target_sources(fuzz_capture PRIVATE ${CMAKE_SOURCE_DIR}/app/CaptureScript.cpp)
target_include_directories(fuzz_capture PRIVATE ${CMAKE_SOURCE_DIR}/app)
