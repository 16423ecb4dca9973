# Benchmarks are separate targets; they never run as tests (speed is not asserted in tests).
find_package(benchmark CONFIG QUIET)
if(NOT benchmark_FOUND)
  message(STATUS "opspace: Google Benchmark not found (libbenchmark-dev): the benchmarks are not built")
  return()
endif()
add_executable(bench_opspace bench_opspace.cpp)
target_link_libraries(bench_opspace PRIVATE opspace::systems benchmark::benchmark
  opspace_compile_options)

# A harness (whole simulations), documented in docs/simulation.md.
add_executable(bench_simulation bench_simulation.cpp)
target_link_libraries(bench_simulation PRIVATE opspace::systems opspace_compile_options)

# The study engine's sweep throughput (docs/studies.md).
add_executable(bench_study bench_study.cpp)
target_link_libraries(bench_study PRIVATE opspace::studies benchmark::benchmark opspace_compile_options)

# The operational-space kernel against its peers (docs/kernel.md). MuJoCo (libmujoco-dev) and
# KDL (liborocos-kdl-dev, kdl_parser) are optional: each peer is built in when found.
add_executable(bench_kernel bench_kernel.cpp)
target_link_libraries(bench_kernel PRIVATE opspace::systems benchmark::benchmark opspace_compile_options)
find_library(OPSPACE_MUJOCO_LIBRARY mujoco)
find_path(OPSPACE_MUJOCO_INCLUDE_DIR mujoco/mujoco.h)
if(OPSPACE_MUJOCO_LIBRARY AND OPSPACE_MUJOCO_INCLUDE_DIR)
  target_compile_definitions(bench_kernel PRIVATE OPSPACE_HAVE_MUJOCO)
  target_include_directories(bench_kernel SYSTEM PRIVATE ${OPSPACE_MUJOCO_INCLUDE_DIR})
  target_link_libraries(bench_kernel PRIVATE ${OPSPACE_MUJOCO_LIBRARY})
  message(STATUS "bench_kernel: MuJoCo peer: ${OPSPACE_MUJOCO_LIBRARY}")
else()
  message(STATUS "bench_kernel: MuJoCo not found (apt-get install libmujoco-dev): no MuJoCo peer")
endif()
find_package(orocos_kdl CONFIG QUIET)
find_library(OPSPACE_BENCH_KDL_PARSER kdl_parser)
find_path(OPSPACE_BENCH_KDL_PARSER_INCLUDE kdl_parser/kdl_parser.hpp)
if(orocos_kdl_FOUND AND OPSPACE_BENCH_KDL_PARSER AND OPSPACE_BENCH_KDL_PARSER_INCLUDE)
  target_compile_definitions(bench_kernel PRIVATE OPSPACE_HAVE_KDL)
  target_include_directories(bench_kernel SYSTEM PRIVATE ${orocos_kdl_INCLUDE_DIRS} ${OPSPACE_BENCH_KDL_PARSER_INCLUDE})
  target_link_libraries(bench_kernel PRIVATE ${OPSPACE_BENCH_KDL_PARSER} ${orocos_kdl_LIBRARIES})
  message(STATUS "bench_kernel: KDL peer")
else()
  message(STATUS "bench_kernel: KDL or kdl_parser not found: no KDL peer")
endif()
# Pinocchio (optional; not a Debian package, never vendored): built in only when CMake finds a
# Pinocchio 3 install, e.g. cmake -S . -B build -DCMAKE_PREFIX_PATH=/path/to/pinocchio/install.
# Its route is its own translation unit, compiled with NDEBUG as Pinocchio's users build it; it
# includes no Simbody header (platform note P1).
find_package(pinocchio 3 CONFIG QUIET)
if(pinocchio_FOUND)
  add_library(opspace_bench_pinocchio OBJECT pinocchio_route.cpp)
  target_link_libraries(opspace_bench_pinocchio PRIVATE pinocchio::pinocchio Eigen3::Eigen)
  target_compile_definitions(opspace_bench_pinocchio PRIVATE NDEBUG)
  target_compile_features(opspace_bench_pinocchio PRIVATE cxx_std_17)
  target_compile_definitions(bench_kernel PRIVATE OPSPACE_HAVE_PINOCCHIO)
  target_link_libraries(bench_kernel PRIVATE opspace_bench_pinocchio pinocchio::pinocchio)
  message(STATUS "bench_kernel: Pinocchio peer: ${pinocchio_DIR} (${pinocchio_VERSION})")
else()
  message(STATUS "bench_kernel: Pinocchio not found (give -DCMAKE_PREFIX_PATH=<its install>): no Pinocchio peer")
endif()
