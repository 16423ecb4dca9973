# Benchmarks are separate targets; they never run as tests (speed is not asserted in tests).
find_package(benchmark REQUIRED CONFIG)
add_executable(bench_opspace bench_opspace.cpp)
target_link_libraries(bench_opspace PRIVATE opspace::systems benchmark::benchmark
  opspace_compile_options)

# A harness (whole simulations), documented in docs/simulation.md.
add_executable(bench_simulation bench_simulation.cpp)
target_link_libraries(bench_simulation PRIVATE opspace::systems opspace_compile_options)

# The study engine's sweep throughput (docs/studies.md).
add_executable(bench_study bench_study.cpp)
target_link_libraries(bench_study PRIVATE opspace::studies benchmark::benchmark opspace_compile_options)
