# studies: the command line and (later) the parametric studies. Sits on top of everything.
# The commit that was built (git describe --always --dirty), for run manifests and --version:
# regenerated at every build, not frozen at configure time (cmake/OpspaceGitDescribe.cmake).
find_package(Git QUIET)
set(OPSPACE_GIT_DESCRIBE_SOURCE ${CMAKE_CURRENT_BINARY_DIR}/generated/git_describe.cpp)
add_custom_target(opspace_git_describe
  COMMAND ${CMAKE_COMMAND} -DGIT_EXECUTABLE=${GIT_EXECUTABLE} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
          -DOUT=${OPSPACE_GIT_DESCRIBE_SOURCE} -P ${PROJECT_SOURCE_DIR}/cmake/OpspaceGitDescribe.cmake
  BYPRODUCTS ${OPSPACE_GIT_DESCRIBE_SOURCE}
  COMMENT "" VERBATIM)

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

# The study engine (specs, sweeps, the runner, checkpoints, shards, merge, run folders),
# <opspace/studies/...>: shared by the opspace command line, the MPI driver and user code.
add_library(opspace_studies opspace/studies/run_folder.cpp opspace/studies/study_spec.cpp
  opspace/studies/sweep_sampler.cpp opspace/studies/study_evaluator.cpp opspace/studies/study_runner.cpp
  opspace/studies/csv_table.cpp opspace/studies/scenario.cpp opspace/studies/scenario_simulation.cpp
  opspace/studies/paper/claims.cpp opspace/studies/paper/identities_claim.cpp opspace/studies/paper/theorem1_claim.cpp
  opspace/studies/paper/invariance_claim.cpp opspace/studies/paper/theorem2_claim.cpp
  opspace/studies/paper/theorem3_claim.cpp opspace/studies/paper/ellipses_claim.cpp
  opspace/studies/paper/anisotropy_claim.cpp opspace/studies/paper/panda_lambda_claim.cpp
  opspace/studies/paper/control_claims.cpp opspace/studies/paper/leakage_claim.cpp
  opspace/studies/paper/figure_data.cpp opspace/studies/view/scene.cpp opspace/studies/view/page.cpp
  opspace/studies/view/run_scene.cpp opspace/studies/view/system_scene.cpp ${OPSPACE_GIT_DESCRIBE_SOURCE})
add_dependencies(opspace_studies opspace_git_describe)
add_library(opspace::studies ALIAS opspace_studies)
set_target_properties(opspace_studies PROPERTIES EXPORT_NAME studies POSITION_INDEPENDENT_CODE ON)
target_include_directories(opspace_studies PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_definitions(opspace_studies PRIVATE OPSPACE_VERSION="${PROJECT_VERSION}"
  OPSPACE_URDFDOM_VERSION="${OPSPACE_URDFDOM_VERSION}")
find_package(Threads REQUIRED)
target_link_libraries(opspace_studies PUBLIC opspace_analysis opspace_systems Threads::Threads
  PRIVATE $<BUILD_INTERFACE:opspace_compile_options> tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json ZLIB::ZLIB
  urdfdom::urdfdom_model)
opspace_install_headers(${CMAKE_CURRENT_SOURCE_DIR}/opspace)
install(TARGETS opspace_studies EXPORT opspaceTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})

# The command line's subcommands as a library (cli/cli_app.hpp): the executable and the CLI fuzz
# target (tests/fuzz) link the same application. Internal: not installed.
add_library(opspace_cli STATIC cli/cli_app.cpp cli/cli_common.cpp cli/inspect_command.cpp
  cli/invariance_command.cpp cli/simulate_command.cpp cli/theorem1_command.cpp
  cli/singularities_command.cpp cli/theorem2_command.cpp cli/theorem3_command.cpp
  cli/summary_command.cpp cli/study_command.cpp cli/paper_command.cpp cli/view_command.cpp)
target_include_directories(opspace_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/cli)
target_compile_definitions(opspace_cli PRIVATE OPSPACE_VERSION="${PROJECT_VERSION}"
  OPSPACE_URDFDOM_VERSION="${OPSPACE_URDFDOM_VERSION}")
target_link_libraries(opspace_cli PUBLIC opspace::studies opspace::analysis opspace::systems CLI11::CLI11
  PRIVATE tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json opspace_compile_options)
add_executable(opspace cli/main.cpp)
target_link_libraries(opspace PRIVATE opspace_cli opspace_compile_options)
install(TARGETS opspace RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# The data the commands read: study specs, scenarios and the plot scripts.
install(DIRECTORY specs scenarios plots DESTINATION ${OPSPACE_INSTALL_DATADIR}/studies
  PATTERN "__pycache__" EXCLUDE)

# The 3-D viewer's bundle (docs/viewer.md): studies/viewer/src with three.js, from npm by the
# lockfile (`npm ci` in studies/viewer, which .ci/install-deps runs), bundled by esbuild into
# share/opspace/viewer/opspace-viewer.js, which `opspace view` and the report inline into their
# pages. Without node or the npm packages the rest builds and `opspace view` says what is missing.
set(OPSPACE_VIEWER_DIR ${CMAKE_CURRENT_SOURCE_DIR}/viewer)
set(OPSPACE_VIEWER_BUNDLE ${CMAKE_BINARY_DIR}/share/opspace/viewer/opspace-viewer.js)
find_program(NODE_EXECUTABLE NAMES node nodejs)
option(OPSPACE_REQUIRE_VIEWER "Fail at configure time when the viewer's bundle cannot be built" OFF)
if(NODE_EXECUTABLE AND EXISTS ${OPSPACE_VIEWER_DIR}/node_modules/three/package.json
   AND EXISTS ${OPSPACE_VIEWER_DIR}/node_modules/esbuild/package.json)
  file(GLOB OPSPACE_VIEWER_SOURCES CONFIGURE_DEPENDS ${OPSPACE_VIEWER_DIR}/src/*.js)
  add_custom_command(OUTPUT ${OPSPACE_VIEWER_BUNDLE}
    COMMAND ${NODE_EXECUTABLE} ${OPSPACE_VIEWER_DIR}/build.mjs ${OPSPACE_VIEWER_BUNDLE}
    DEPENDS ${OPSPACE_VIEWER_SOURCES} ${OPSPACE_VIEWER_DIR}/build.mjs ${OPSPACE_VIEWER_DIR}/package-lock.json
    WORKING_DIRECTORY ${OPSPACE_VIEWER_DIR}
    COMMENT "Bundling the 3-D viewer (three.js) into share/opspace/viewer" VERBATIM)
  add_custom_target(opspace_viewer ALL DEPENDS ${OPSPACE_VIEWER_BUNDLE})
  add_dependencies(opspace opspace_viewer)  # a build of the command (any target list) has its viewer
  install(FILES ${OPSPACE_VIEWER_BUNDLE} DESTINATION ${OPSPACE_INSTALL_DATADIR}/viewer)
  set(OPSPACE_HAVE_VIEWER ON)
  message(STATUS "opspace: building the 3-D viewer's bundle (node ${NODE_EXECUTABLE})")
else()
  set(OPSPACE_HAVE_VIEWER OFF)
  if(OPSPACE_REQUIRE_VIEWER)
    message(FATAL_ERROR "opspace: the 3-D viewer needs node and `npm ci` in ${OPSPACE_VIEWER_DIR}")
  endif()
  message(STATUS "opspace: no node or no npm packages in studies/viewer: the 3-D viewer is not built (npm ci there)")
endif()
set(OPSPACE_HAVE_VIEWER ${OPSPACE_HAVE_VIEWER} PARENT_SCOPE)
set(OPSPACE_VIEWER_BUNDLE ${OPSPACE_VIEWER_BUNDLE} PARENT_SCOPE)

# The MPI driver (optional: Debian libopenmpi-dev). Off, or without MPI, everything else builds.
option(OPSPACE_BUILD_MPI "Build opspace-mpi when MPI is found" ON)
if(OPSPACE_BUILD_MPI)
  find_package(MPI COMPONENTS CXX QUIET)
  if(MPI_CXX_FOUND)
    add_executable(opspace-mpi mpi/opspace_mpi.cpp)
    target_link_libraries(opspace-mpi PRIVATE opspace::studies MPI::MPI_CXX CLI11::CLI11 opspace_compile_options)
    install(TARGETS opspace-mpi RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
    message(STATUS "opspace: building opspace-mpi (MPI ${MPI_CXX_VERSION})")
  else()
    message(STATUS "opspace: MPI not found; opspace-mpi is not built")
  endif()
endif()

if(OPSPACE_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
