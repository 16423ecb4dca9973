# opspace's examples: small programs on the public API (docs/api.md).
#
# In the opspace tree they are built with it (OPSPACE_BUILD_EXAMPLES, on by default). On their
# own they are a consumer project of an installed opspace:
#   cmake --install build --prefix /opt/opspace
#   cmake -S examples -B build-examples -DCMAKE_PREFIX_PATH=/opt/opspace && cmake --build build-examples
cmake_minimum_required(VERSION 3.22)
if(NOT DEFINED PROJECT_NAME)
  project(opspace_examples LANGUAGES CXX)
  set(CMAKE_CXX_STANDARD 17)
  set(CMAKE_CXX_STANDARD_REQUIRED ON)
  if(NOT CMAKE_BUILD_TYPE)
    set(CMAKE_BUILD_TYPE Release)
  endif()
  find_package(opspace 0.2 REQUIRED)
endif()

foreach(example lambda_at_configuration panda_controller_simulation theorem2_own_macro_mini study_from_code)
  add_executable(${example} ${example}.cpp)
  target_link_libraries(${example} PRIVATE opspace::opspace)
  if(TARGET opspace_compile_options)  # in-tree: the project's warnings (and -Werror in CI)
    target_link_libraries(${example} PRIVATE opspace_compile_options)
  endif()
endforeach()
