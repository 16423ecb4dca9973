# Compiler flags shared by every opspace target (never exported: a consumer keeps its own).

add_library(opspace_compile_options INTERFACE)
target_compile_options(opspace_compile_options INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wold-style-cast -Wcast-align
  -Woverloaded-virtual -Wdouble-promotion -Wformat=2)
if(OPSPACE_WERROR)
  target_compile_options(opspace_compile_options INTERFACE -Werror)
endif()
# Eigen's asserts go in optimized builds; NDEBUG itself is never defined (P1, opspace_simbody).
target_compile_definitions(opspace_compile_options INTERFACE
  $<$<NOT:$<CONFIG:Debug>>:EIGEN_NO_DEBUG>)
