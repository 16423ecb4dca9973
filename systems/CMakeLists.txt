# systems: the shipped robot models and the registries that name them. Code in opspace/systems
# (<opspace/systems/...>); the data (robots.toml, macro_mini.toml, multi_arm.toml, models/) is
# installed to share/opspace/systems and found through opspace::dataDirectory().
add_library(opspace_systems opspace/systems/shipped_robots.cpp opspace/systems/shipped_singularities.cpp opspace/systems/dual_arm.cpp
  opspace/systems/macro_mini_systems.cpp opspace/systems/multi_arm_systems.cpp
  opspace/systems/shipped_models.cpp opspace/systems/system_registry.cpp)
add_library(opspace::systems ALIAS opspace_systems)
set_target_properties(opspace_systems PROPERTIES EXPORT_NAME systems POSITION_INDEPENDENT_CODE ON)
target_include_directories(opspace_systems PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(opspace_systems PUBLIC opspace_toolkit
  PRIVATE $<BUILD_INTERFACE:opspace_compile_options> tomlplusplus::tomlplusplus tinyxml2::tinyxml2 opspace_simbody)

opspace_install_headers(${CMAKE_CURRENT_SOURCE_DIR}/opspace)
install(TARGETS opspace_systems EXPORT opspaceTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(FILES robots.toml macro_mini.toml multi_arm.toml README.md DESTINATION ${OPSPACE_INSTALL_DATADIR}/systems)
install(DIRECTORY models DESTINATION ${OPSPACE_INSTALL_DATADIR}/systems)
