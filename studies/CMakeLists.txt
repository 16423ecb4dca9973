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

add_executable(opspace cli/main.cpp cli/cli_common.cpp cli/run_folder.cpp cli/inspect_command.cpp
  cli/invariance_command.cpp cli/simulate_command.cpp cli/scenario.cpp cli/theorem1_command.cpp
  cli/singularities_command.cpp cli/theorem2_command.cpp cli/theorem3_command.cpp
  cli/summary_command.cpp)
target_include_directories(opspace PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/cli)
target_compile_definitions(opspace PRIVATE OPSPACE_VERSION="${PROJECT_VERSION}"
  OPSPACE_GIT_DESCRIBE="${OPSPACE_GIT_DESCRIBE}" OPSPACE_URDFDOM_VERSION="${OPSPACE_URDFDOM_VERSION}")
target_link_libraries(opspace PRIVATE opspace::analysis opspace::systems CLI11::CLI11 tomlplusplus::tomlplusplus
  opspace_compile_options)

if(OPSPACE_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
