cmake_minimum_required(VERSION 3.22)
project(opspace VERSION 0.2.0 LANGUAGES CXX
  DESCRIPTION "Khatib's operational space framework on Simbody, verified")

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(PROJECT_IS_TOP_LEVEL AND NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(OPSPACE_WERROR "Treat warnings as errors (CI turns this on)" OFF)
option(OPSPACE_BUILD_TESTS "Build the GoogleTest suite" ${PROJECT_IS_TOP_LEVEL})
option(OPSPACE_BUILD_BENCHMARKS "Build the Google Benchmark targets (needs libbenchmark-dev)" ${PROJECT_IS_TOP_LEVEL})
option(OPSPACE_BUILD_EXAMPLES "Build examples/ in-tree" ${PROJECT_IS_TOP_LEVEL})
option(OPSPACE_BUILD_PYTHON "Build the Python module (needs pybind11-dev, python3-dev; docs/python.md)" ON)
option(OPSPACE_BUILD_FUZZERS "Build the libFuzzer targets in tests/fuzz (clang only; docs/reliability.md)" OFF)

include(GNUInstallDirs)
# Where the data (shipped systems, study specs, scenarios, plot scripts) is installed, relative
# to the prefix; the build tree mirrors it under ${CMAKE_BINARY_DIR}/share/opspace, so built and
# installed binaries find it the same way (opspace::dataDirectory(), <opspace/io/data_directory.hpp>).
set(OPSPACE_INSTALL_DATADIR ${CMAKE_INSTALL_DATADIR}/opspace)
set(OPSPACE_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/opspace)
# Installed executables find libopspace_integrators.so beside them (relocatable prefix).
if(NOT DEFINED CMAKE_INSTALL_RPATH)
  set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
endif()

# Platform note P1: Debian's Simbody is built without NDEBUG and some of its classes change
# layout with it. Every target that sees Simbody's headers gets -UNDEBUG (after the build
# type's -DNDEBUG), through opspace_simbody's INTERFACE, so also a consumer's targets; no
# cache variable is changed (see cmake/OpspaceCompilerFlags.cmake and docs/install.md).
include(cmake/OpspaceCompilerFlags.cmake)
include(cmake/OpspaceDependencies.cmake)

# Installs the public headers of one module's opspace/ folder (detail/ folders are internal).
function(opspace_install_headers dir)
  install(DIRECTORY ${dir}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/opspace
    FILES_MATCHING PATTERN "*.hpp" PATTERN "detail" EXCLUDE)
endfunction()

add_subdirectory(toolkit)
add_subdirectory(systems)
add_subdirectory(analysis)
add_subdirectory(studies)
if(OPSPACE_BUILD_PYTHON)
  add_subdirectory(python)
endif()

# opspace::opspace: everything (toolkit, systems, analysis, the study engine).
add_library(opspace_all INTERFACE)
add_library(opspace::opspace ALIAS opspace_all)
set_target_properties(opspace_all PROPERTIES EXPORT_NAME opspace)
target_link_libraries(opspace_all INTERFACE opspace_studies opspace_analysis opspace_systems opspace_toolkit)
install(TARGETS opspace_all opspace_simbody EXPORT opspaceTargets)

# The build tree's data folder: links to the sources, so an edited scenario is seen at once.
file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/share/opspace/studies)
foreach(link systems studies/specs studies/scenarios studies/plots)
  if(NOT EXISTS ${CMAKE_BINARY_DIR}/share/opspace/${link})
    file(CREATE_LINK ${PROJECT_SOURCE_DIR}/${link} ${CMAKE_BINARY_DIR}/share/opspace/${link} SYMBOLIC)
  endif()
endforeach()

# The CMake package (find_package(opspace)) and the pkg-config file.
include(CMakePackageConfigHelpers)
install(EXPORT opspaceTargets NAMESPACE opspace:: DESTINATION ${OPSPACE_INSTALL_CMAKEDIR})
configure_package_config_file(cmake/opspaceConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/opspaceConfig.cmake
  INSTALL_DESTINATION ${OPSPACE_INSTALL_CMAKEDIR} PATH_VARS OPSPACE_INSTALL_DATADIR)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/opspaceConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/opspaceConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/opspaceConfigVersion.cmake
  DESTINATION ${OPSPACE_INSTALL_CMAKEDIR})
configure_file(cmake/opspace.pc.in ${CMAKE_CURRENT_BINARY_DIR}/opspace.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/opspace.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

# The API reference (Debian doxygen): cmake --build build --target docs -> build/docs/html.
find_package(Doxygen QUIET)
if(DOXYGEN_FOUND)
  set(DOXYGEN_PROJECT_NAME "opspace")
  set(DOXYGEN_PROJECT_NUMBER ${PROJECT_VERSION})
  set(DOXYGEN_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/docs)
  set(DOXYGEN_GENERATE_LATEX NO)
  set(DOXYGEN_EXTRACT_ALL YES)
  set(DOXYGEN_WARN_IF_UNDOCUMENTED NO)
  set(DOXYGEN_EXCLUDE_PATTERNS "*/detail/*")
  set(DOXYGEN_FILE_PATTERNS "*.hpp" "*.md")
  set(DOXYGEN_STRIP_FROM_INC_PATH ${PROJECT_SOURCE_DIR}/toolkit ${PROJECT_SOURCE_DIR}/analysis
    ${PROJECT_SOURCE_DIR}/systems ${PROJECT_SOURCE_DIR}/studies)
  set(DOXYGEN_USE_MDFILE_AS_MAINPAGE ${PROJECT_SOURCE_DIR}/docs/api.md)
  set(DOXYGEN_WARN_LOGFILE ${CMAKE_BINARY_DIR}/docs/doxygen-warnings.log)
  doxygen_add_docs(docs ${PROJECT_SOURCE_DIR}/docs/api.md ${PROJECT_SOURCE_DIR}/toolkit/opspace
    ${PROJECT_SOURCE_DIR}/analysis/opspace ${PROJECT_SOURCE_DIR}/systems/opspace ${PROJECT_SOURCE_DIR}/studies/opspace
    COMMENT "The opspace API reference (build/docs/html/index.html)")
else()
  message(STATUS "opspace: doxygen not found (apt-get install doxygen): no 'docs' target")
endif()

if(OPSPACE_BUILD_FUZZERS)
  add_subdirectory(tests/fuzz)
endif()
if(OPSPACE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(OPSPACE_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
