# The test suite. Same assertions in every build type (P1: NDEBUG is never defined).
find_package(GTest REQUIRED CONFIG)
include(GoogleTest)

add_library(opspace_test_support STATIC support/reference_dynamics.cpp)
target_include_directories(opspace_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(opspace_test_support
  PUBLIC opspace::toolkit GTest::gtest
  PRIVATE opspace_compile_options urdfdom::urdfdom_model tinyxml2::tinyxml2)

function(opspace_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE opspace_test_support opspace::systems opspace::analysis
    GTest::gtest_main opspace_compile_options)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endfunction()

opspace_test(test_model model/test_urdf_errors.cpp model/test_urdf_loading.cpp)
target_compile_definitions(test_model PRIVATE OPSPACE_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
opspace_test(test_opspace opspace/test_shipped_robots.cpp opspace/test_operational_space_model.cpp)

opspace_test(test_cli cli/test_cli.cpp)
target_compile_definitions(test_cli PRIVATE OPSPACE_CLI="$<TARGET_FILE:opspace>"
  OPSPACE_SYSTEMS_DIR="${PROJECT_SOURCE_DIR}/systems")
add_dependencies(test_cli opspace)

# P2: the static SUNDIALS libraries must come before Simbody on the link line, so that the
# test's own calls bind to them and not to libSimTKmath's bundled copy.
add_executable(test_platform test_p2_sundials_and_simbody.cpp)
target_link_libraries(test_platform PRIVATE opspace_sundials opspace_simbody GTest::gtest_main
  opspace_compile_options)
gtest_discover_tests(test_platform DISCOVERY_TIMEOUT 60)
