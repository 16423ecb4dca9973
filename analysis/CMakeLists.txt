# analysis: numerical verification of the models (identities, Theorems 1-3 as they land).
add_library(opspace_analysis consistency_checks.cpp representation_invariance.cpp dynamic_consistency.cpp
  singularity_analysis.cpp reduced_effective_inertia.cpp augmented_object.cpp sweep_quantities.cpp)
add_library(opspace::analysis ALIAS opspace_analysis)
target_include_directories(opspace_analysis PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(opspace_analysis PUBLIC opspace::toolkit PRIVATE opspace_compile_options)
