# libFuzzer harnesses, one per reader (DDA_FUZZ=ON, clang only; scripts/fuzz.sh builds and runs them).
foreach(t blk run_control sidecar obj obj_scene results results_post asc checkpoint)
  add_executable(fuzz_${t} fuzz_main.cpp)
  target_compile_definitions(fuzz_${t} PRIVATE DDA_FUZZ_TARGET="${t}")
  target_link_libraries(fuzz_${t} PRIVATE dda nlohmann_json::nlohmann_json)
  target_compile_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
endforeach()
