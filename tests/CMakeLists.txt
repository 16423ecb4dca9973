# The test suite. Same assertions in every build type (P1: NDEBUG is never defined).
find_package(GTest REQUIRED CONFIG)
include(GoogleTest)

add_library(opspace_test_support STATIC support/reference_dynamics.cpp support/cli_runner.cpp support/urdf_text_perturbation.cpp)
target_include_directories(opspace_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(opspace_test_support
  PUBLIC opspace::toolkit opspace::studies GTest::gtest
  PRIVATE opspace_compile_options urdfdom::urdfdom_model tinyxml2::tinyxml2
  PUBLIC nlohmann_json::nlohmann_json)

# A test whose prerequisite is missing: registered, and reported by ctest as skipped with why.
function(opspace_skipped_test name why)
  add_test(NAME ${name} COMMAND sh -c "echo 'skipped: ${why}'; exit 77")
  set_tests_properties(${name} PROPERTIES SKIP_RETURN_CODE 77)
endfunction()

function(opspace_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE opspace_test_support opspace::systems opspace::analysis
    GTest::gtest_main opspace_compile_options)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endfunction()

opspace_test(test_model model/test_urdf_errors.cpp model/test_urdf_loading.cpp model/test_inertial_edit.cpp
  model/test_macro_mini.cpp)
target_compile_definitions(test_model PRIVATE OPSPACE_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
opspace_test(test_opspace opspace/test_shipped_robots.cpp opspace/test_operational_space_model.cpp
  opspace/test_orientation_representation.cpp opspace/test_task_coordinates.cpp
  opspace/test_singularity_measures.cpp opspace/test_numeric_singularities.cpp opspace/test_small_dense_spectra.cpp opspace/test_kinematic_tree.cpp opspace/test_operational_space_kernel.cpp
  opspace/test_model_api.cpp opspace/test_regularized_inverse.cpp io/test_progress.cpp io/test_enum_names.cpp io/test_csv_writer.cpp)
target_compile_definitions(test_opspace PRIVATE OPSPACE_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
# Its own binary: it replaces the global operator new to count allocations.
opspace_test(test_kernel_allocations opspace/test_kernel_allocations.cpp)

opspace_test(test_cli cli/test_cli.cpp cli/test_bad_input_catalog.cpp cli/test_user_systems.cpp)
target_compile_definitions(test_cli PRIVATE OPSPACE_CLI="$<TARGET_FILE:opspace>"
  OPSPACE_BAD_INPUTS="${CMAKE_CURRENT_SOURCE_DIR}/bad_inputs" OPSPACE_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
add_dependencies(test_cli opspace)

# P2: the static SUNDIALS libraries must come before Simbody on the link line, so that the
# test's own calls bind to them and not to libSimTKmath's bundled copy.
add_executable(test_platform test_p2_sundials_and_simbody.cpp)
target_link_libraries(test_platform PRIVATE opspace_sundials opspace_simbody GTest::gtest_main
  opspace_compile_options)
gtest_discover_tests(test_platform DISCOVERY_TIMEOUT 60)

# Cross-check against a third-party implementation (Orocos KDL) on URDFs written by someone
# else: DART's example models, shipped by Debian's dart-doc package (.ci/install-deps). Optional:
# without KDL or dart-doc the cross-check is registered as a skipped test that says what is missing.
find_package(orocos_kdl CONFIG QUIET)
# kdl_parser's own CMake config drags in ROS 2's ament tooling, so locate it directly.
find_library(OPSPACE_KDL_PARSER_LIBRARY kdl_parser)
find_path(OPSPACE_KDL_PARSER_INCLUDE_DIR kdl_parser/kdl_parser.hpp)
set(OPSPACE_THIRD_PARTY_URDF_DIR "/usr/share/doc/dart/data/urdf" CACHE PATH
  "DART's example URDFs (Debian package dart-doc), used by test_crosscheck")
set(crosscheck_missing "")
if(NOT orocos_kdl_FOUND)
  list(APPEND crosscheck_missing "Orocos KDL (liborocos-kdl-dev)")
endif()
if(NOT OPSPACE_KDL_PARSER_LIBRARY OR NOT OPSPACE_KDL_PARSER_INCLUDE_DIR)
  list(APPEND crosscheck_missing "kdl_parser (libkdl-parser-dev)")
endif()
if(NOT EXISTS "${OPSPACE_THIRD_PARTY_URDF_DIR}/wam/wam.urdf")
  list(APPEND crosscheck_missing "DART's example URDFs in ${OPSPACE_THIRD_PARTY_URDF_DIR} (dart-doc)")
endif()
if(crosscheck_missing)
  string(JOIN ", " crosscheck_missing_text ${crosscheck_missing})
  message(STATUS "opspace: test_crosscheck skipped: missing ${crosscheck_missing_text} (.ci/install-deps installs them)")
  opspace_skipped_test(crosscheck_kdl "needs ${crosscheck_missing_text}")
else()
  opspace_test(test_crosscheck crosscheck/test_kdl_crosscheck.cpp)
  target_include_directories(test_crosscheck SYSTEM PRIVATE ${orocos_kdl_INCLUDE_DIRS} ${OPSPACE_KDL_PARSER_INCLUDE_DIR})
  target_link_libraries(test_crosscheck PRIVATE ${OPSPACE_KDL_PARSER_LIBRARY} ${orocos_kdl_LIBRARIES})
  target_compile_definitions(test_crosscheck PRIVATE OPSPACE_CLI="$<TARGET_FILE:opspace>"
    OPSPACE_THIRD_PARTY_URDF_DIR="${OPSPACE_THIRD_PARTY_URDF_DIR}")
  add_dependencies(test_crosscheck opspace)
endif()

opspace_test(test_sim sim/test_simulation.cpp sim/test_closed_chain.cpp sim/test_contact.cpp sim/test_joint_limits.cpp)

opspace_test(test_simulate cli/test_simulate.cpp cli/test_output_faults.cpp)
target_compile_definitions(test_simulate PRIVATE OPSPACE_CLI="$<TARGET_FILE:opspace>")
add_dependencies(test_simulate opspace)

opspace_test(test_study cli/test_study.cpp)
# The paper report's 3-D views exist only when the viewer's bundle is built (studies/CMakeLists.txt).
if(OPSPACE_HAVE_VIEWER)
  target_compile_definitions(test_study PRIVATE OPSPACE_HAVE_VIEWER=1)
else()
  target_compile_definitions(test_study PRIVATE OPSPACE_HAVE_VIEWER=0)
endif()
opspace_test(test_view studies/test_view_scene.cpp)
# The paper's claims and their mutations (issue #19).
opspace_test(test_paper_claims studies/test_paper_claims.cpp studies/test_paper_control_claims.cpp
  studies/test_paper_figures.cpp)
target_compile_definitions(test_study PRIVATE OPSPACE_CLI="$<TARGET_FILE:opspace>")
if(TARGET opspace-mpi)  # the MPI path with 2 ranks (Debian OpenMPI)
  target_compile_definitions(test_study PRIVATE OPSPACE_MPI_DRIVER="$<TARGET_FILE:opspace-mpi>"
    OPSPACE_MPIEXEC="${MPIEXEC_EXECUTABLE}")
  add_dependencies(test_study opspace-mpi)
endif()
target_link_libraries(test_study PRIVATE opspace::systems)
add_dependencies(test_study opspace)

opspace_test(test_analysis analysis/test_dynamic_consistency.cpp analysis/test_singularity_analysis.cpp
  analysis/test_reduced_effective_inertia.cpp analysis/test_augmented_object.cpp)

opspace_test(test_control control/test_motion_force.cpp control/test_operational_space_controller.cpp
  control/test_task_hierarchy.cpp control/test_singularity_control.cpp
  control/test_dextrous_coordination.cpp control/test_force_distribution.cpp
  control/test_augmented_object_controller.cpp)
target_compile_definitions(test_control PRIVATE OPSPACE_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")

# The study driver (studies/plots/run_study.py, Debian python3-matplotlib): runs its
# simulations, writes summary.csv, the figure and the manifest. A short duration keeps it fast.
find_program(OPSPACE_DEBIAN_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(OPSPACE_DEBIAN_PYTHON)
  foreach(study null-space model-error track-circle press-slide singular-sweep singular-crossing macro-mini multi-arm)
    set(out "${CMAKE_CURRENT_BINARY_DIR}/study_${study}")
    add_test(NAME study_${study} COMMAND sh -c
      "rm -rf '${out}' && '${OPSPACE_DEBIAN_PYTHON}' '${PROJECT_SOURCE_DIR}/studies/plots/run_study.py' ${study} --opspace '$<TARGET_FILE:opspace>' --out '${out}' --duration 0.3 --samples 2000 && test -s '${out}/summary.csv' && test -s '${out}/manifest.json' && ls '${out}'/*.png")
  endforeach()
endif()

# The notebooks (notebooks-data/*.ipynb), executed headless by Debian's jupyter-nbconvert on
# fresh study and paper runs (.ci/install-deps installs Jupyter, so CI always runs it).
find_program(OPSPACE_JUPYTER jupyter)
if(OPSPACE_JUPYTER)
  set(notebook_module "")
  if(OPSPACE_PYTHON_BUILT)
    set(notebook_module ${CMAKE_BINARY_DIR}/python)
  endif()
  add_test(NAME notebooks COMMAND bash ${PROJECT_SOURCE_DIR}/tests/notebooks/run_notebooks.sh $<TARGET_FILE:opspace>
    ${PROJECT_SOURCE_DIR} ${notebook_module})
  set_tests_properties(notebooks PROPERTIES TIMEOUT 600)
else()
  message(STATUS "opspace: jupyter not found; the notebooks test is not registered")
endif()

# The 3-D viewer in a real browser (tests/viewer, docs/viewer.md): Debian's headless Chromium
# loads the pages `opspace view` writes; the pixels are checked against predictions made
# without three.js. Needs the viewer's bundle (node and `npm ci` in studies/viewer), chromium
# and python3-pil, which .ci/install-deps installs.
find_program(OPSPACE_CHROMIUM NAMES chromium chromium-browser)
foreach(t view_robot view_run view_report)
  if(NOT OPSPACE_HAVE_VIEWER)
    opspace_skipped_test(viewer_${t} "needs the viewer's bundle: node and npm ci in studies/viewer (.ci/install-deps)")
  elseif(NOT OPSPACE_CHROMIUM OR NOT OPSPACE_DEBIAN_PYTHON)
    opspace_skipped_test(viewer_${t} "needs Debian's chromium and python3 with pytest, numpy and PIL (.ci/install-deps)")
  else()
    add_test(NAME viewer_${t} COMMAND ${OPSPACE_DEBIAN_PYTHON} -m pytest -q -p no:cacheprovider
      ${CMAKE_CURRENT_SOURCE_DIR}/viewer/test_${t}.py)
    set_tests_properties(viewer_${t} PROPERTIES TIMEOUT 900 ENVIRONMENT
      "OPSPACE_CLI=$<TARGET_FILE:opspace>;OPSPACE_TEST_DATA=${CMAKE_CURRENT_SOURCE_DIR}/data;OPSPACE_SCENARIOS=${PROJECT_SOURCE_DIR}/studies/scenarios")
  endif()
endforeach()

# The Python module's pytest suite (python/tests, Debian python3-pytest), one ctest entry per
# file, against the module in the build tree and the command line of the same build.
if(OPSPACE_PYTHON_BUILT)
  execute_process(COMMAND ${OPSPACE_PYTHON_EXECUTABLE} -c "import pytest, numpy"
    RESULT_VARIABLE pytest_missing OUTPUT_QUIET ERROR_QUIET)
  file(GLOB python_tests ${PROJECT_SOURCE_DIR}/python/tests/test_*.py)
  foreach(t ${python_tests})
    get_filename_component(name ${t} NAME_WE)
    if(pytest_missing)
      opspace_skipped_test(python_${name} "needs pytest and numpy for ${OPSPACE_PYTHON_EXECUTABLE} (python3-pytest, python3-numpy)")
    else()
      add_test(NAME python_${name} COMMAND ${OPSPACE_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider ${t})
      set_tests_properties(python_${name} PROPERTIES TIMEOUT 600 ENVIRONMENT
        "PYTHONPATH=${CMAKE_BINARY_DIR}/python;OPSPACE_CLI=$<TARGET_FILE:opspace>;PYTHONDONTWRITEBYTECODE=1")
    endif()
  endforeach()
  add_test(NAME python_pip_install COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/pip_install.sh
    ${OPSPACE_PYTHON_EXECUTABLE} ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
  set_tests_properties(python_pip_install PROPERTIES TIMEOUT 600)
else()
  opspace_skipped_test(python_module "the Python module was not built (pybind11-dev, python3-dev)")
endif()

# The installed package, consumed as a separate project (find_package and pkg-config), and the
# installed Python module imported from the prefix.
add_test(NAME install_consumer COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/consume_installed_package.sh
  ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(install_consumer PROPERTIES TIMEOUT 1500)
if(OPSPACE_PYTHON_BUILT)
  set_tests_properties(install_consumer PROPERTIES ENVIRONMENT
    "OPSPACE_PYTHON=${OPSPACE_PYTHON_EXECUTABLE};OPSPACE_PYTHON_SITE=${OPSPACE_PYTHON_INSTALL_DIR}")
endif()

# The examples, built in-tree, run as a user runs them.
if(OPSPACE_BUILD_EXAMPLES)
  add_test(NAME example_lambda_at_configuration COMMAND sh -c
    "$<TARGET_FILE:lambda_at_configuration> | grep -q 'Lambda (eq. 17)'")
  add_test(NAME example_lambda_bad_input COMMAND sh -c
    "$<TARGET_FILE:lambda_at_configuration> /nonexistent.urdf tip; test $? -eq 2")
  add_test(NAME example_theorem2_own_macro_mini COMMAND $<TARGET_FILE:theorem2_own_macro_mini>)
  add_test(NAME example_panda_controller_simulation COMMAND $<TARGET_FILE:panda_controller_simulation> 0.5)
  add_test(NAME example_study_from_code COMMAND sh -c
    "rm -rf '${CMAKE_CURRENT_BINARY_DIR}/example_study' && $<TARGET_FILE:study_from_code> '${CMAKE_CURRENT_BINARY_DIR}/example_study'")
endif()

# The API reference builds (Doxygen) and has a page for the Model/Data API.
if(TARGET docs)
  add_test(NAME api_reference COMMAND sh -c
    "'${CMAKE_COMMAND}' --build '${CMAKE_BINARY_DIR}' --target docs > /dev/null && test -s '${CMAKE_BINARY_DIR}/docs/html/index.html' && grep -rlq 'opspace::Model' '${CMAKE_BINARY_DIR}/docs/html'")
  set_tests_properties(api_reference PROPERTIES TIMEOUT 600)
else()
  opspace_skipped_test(api_reference "needs doxygen")
endif()

# The commit named in manifests and --version is the one built (regenerated at every build).
find_package(Git QUIET)
if(GIT_FOUND)
  add_test(NAME build_git_describe COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/provenance/test_git_describe.sh
    ${PROJECT_SOURCE_DIR}/cmake/OpspaceGitDescribe.cmake)
else()
  opspace_skipped_test(build_git_describe "git not found")
endif()
