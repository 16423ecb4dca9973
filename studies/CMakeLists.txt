# studies: the command line and (later) the parametric studies. Sits on top of everything.
find_package(Git QUIET)
set(OPSPACE_GIT_DESCRIBE "unknown")
if(GIT_FOUND)
  execute_process(COMMAND ${GIT_EXECUTABLE} describe --always --dirty
    WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} OUTPUT_VARIABLE OPSPACE_GIT_DESCRIBE
    OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  if(NOT OPSPACE_GIT_DESCRIBE)
    set(OPSPACE_GIT_DESCRIBE "unknown")
  endif()
endif()

# urdfdom ships no version file on Debian: ask dpkg at configure time (for run manifests).
set(OPSPACE_URDFDOM_VERSION "unknown")
find_program(DPKG_QUERY dpkg-query)
if(DPKG_QUERY)
  execute_process(COMMAND ${DPKG_QUERY} -W "-f=\${Version}" liburdfdom-dev
    OUTPUT_VARIABLE OPSPACE_URDFDOM_VERSION OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  if(NOT OPSPACE_URDFDOM_VERSION)
    set(OPSPACE_URDFDOM_VERSION "unknown")
  endif()
endif()

# The study engine (specs, sweeps, the runner, checkpoints, shards, merge, run folders): shared
# by the opspace command line and the optional MPI driver.
add_library(opspace_studies STATIC engine/run_folder.cpp engine/study_spec.cpp engine/sweep_sampler.cpp
  engine/study_evaluator.cpp engine/study_runner.cpp engine/csv_table.cpp)
add_library(opspace::studies ALIAS opspace_studies)
target_include_directories(opspace_studies PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/engine)
target_compile_definitions(opspace_studies PRIVATE OPSPACE_VERSION="${PROJECT_VERSION}"
  OPSPACE_GIT_DESCRIBE="${OPSPACE_GIT_DESCRIBE}" OPSPACE_URDFDOM_VERSION="${OPSPACE_URDFDOM_VERSION}"
  OPSPACE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
find_package(Threads REQUIRED)
target_link_libraries(opspace_studies PUBLIC opspace::analysis opspace::systems tomlplusplus::tomlplusplus Threads::Threads
  PRIVATE opspace_compile_options)

add_executable(opspace cli/main.cpp cli/cli_common.cpp cli/inspect_command.cpp
  cli/invariance_command.cpp cli/simulate_command.cpp cli/scenario.cpp cli/theorem1_command.cpp
  cli/singularities_command.cpp cli/theorem2_command.cpp cli/theorem3_command.cpp
  cli/summary_command.cpp cli/study_command.cpp cli/paper_command.cpp)
target_include_directories(opspace PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/cli)
target_compile_definitions(opspace PRIVATE OPSPACE_VERSION="${PROJECT_VERSION}"
  OPSPACE_GIT_DESCRIBE="${OPSPACE_GIT_DESCRIBE}" OPSPACE_URDFDOM_VERSION="${OPSPACE_URDFDOM_VERSION}"
  OPSPACE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(opspace PRIVATE opspace::studies opspace::analysis opspace::systems CLI11::CLI11 tomlplusplus::tomlplusplus
  opspace_compile_options)

# The MPI driver (optional: Debian libopenmpi-dev). Off, or without MPI, everything else builds.
option(OPSPACE_BUILD_MPI "Build opspace-mpi when MPI is found" ON)
if(OPSPACE_BUILD_MPI)
  find_package(MPI COMPONENTS CXX QUIET)
  if(MPI_CXX_FOUND)
    add_executable(opspace-mpi mpi/opspace_mpi.cpp)
    target_link_libraries(opspace-mpi PRIVATE opspace::studies MPI::MPI_CXX CLI11::CLI11 opspace_compile_options)
    message(STATUS "opspace: building opspace-mpi (MPI ${MPI_CXX_VERSION})")
  else()
    message(STATUS "opspace: MPI not found; opspace-mpi is not built")
  endif()
endif()

if(OPSPACE_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
