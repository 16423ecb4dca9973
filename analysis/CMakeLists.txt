# analysis: numerical verification of the models (identities, Theorems 1-3), <opspace/analysis/...>.
add_library(opspace_analysis opspace/analysis/consistency_checks.cpp opspace/analysis/representation_invariance.cpp
  opspace/analysis/dynamic_consistency.cpp opspace/analysis/singularity_analysis.cpp
  opspace/analysis/reduced_effective_inertia.cpp opspace/analysis/augmented_object.cpp
  opspace/analysis/sweep_quantities.cpp opspace/analysis/inertia_ellipsoid.cpp opspace/analysis/sampling_ranges.cpp)
add_library(opspace::analysis ALIAS opspace_analysis)
set_target_properties(opspace_analysis PROPERTIES EXPORT_NAME analysis POSITION_INDEPENDENT_CODE ON)
target_include_directories(opspace_analysis PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(opspace_analysis PUBLIC opspace_toolkit PRIVATE $<BUILD_INTERFACE:opspace_compile_options>)

opspace_install_headers(${CMAKE_CURRENT_SOURCE_DIR}/opspace)
install(TARGETS opspace_analysis EXPORT opspaceTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
