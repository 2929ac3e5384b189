# Micro-benchmarks (not run by CTest). Enable from the top level with add_subdirectory(bench).
add_executable(solve_bench solve_bench.cpp)
target_link_libraries(solve_bench PRIVATE dda)
set_target_properties(solve_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
