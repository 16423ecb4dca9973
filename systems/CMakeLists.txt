# systems: the shipped robot models and the registry that names them.
add_library(opspace_systems shipped_robots.cpp dual_arm.cpp macro_mini_systems.cpp multi_arm_systems.cpp)
add_library(opspace::systems ALIAS opspace_systems)
target_include_directories(opspace_systems PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(opspace_systems PRIVATE
  OPSPACE_SYSTEMS_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(opspace_systems PUBLIC opspace::toolkit
  PRIVATE opspace_compile_options tomlplusplus::tomlplusplus tinyxml2::tinyxml2 opspace_simbody)
