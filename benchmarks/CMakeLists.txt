# Google Benchmark executables: built with the project, never run by the tests.
add_executable(bench_checkpoint bench_checkpoint.cpp)
target_link_libraries(bench_checkpoint PRIVATE jetsph_core benchmark::benchmark)
add_executable(bench_solver bench_solver.cpp)
target_link_libraries(bench_solver PRIVATE jetsph_core benchmark::benchmark)
