# Compiler flags shared by every opspace target.

# P1: never compile against Debian's Simbody with -DNDEBUG.
foreach(cfg RELEASE RELWITHDEBINFO MINSIZEREL)
  foreach(var CMAKE_CXX_FLAGS_${cfg} CMAKE_C_FLAGS_${cfg})
    string(REGEX REPLACE "(^| )[-/]DNDEBUG( |$)" " " ${var} "${${var}}")
    set(${var} "${${var}}" CACHE STRING "NDEBUG stripped (platform note P1)" FORCE)
  endforeach()
endforeach()

add_library(opspace_compile_options INTERFACE)
target_compile_options(opspace_compile_options INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wold-style-cast -Wcast-align
  -Woverloaded-virtual -Wdouble-promotion -Wformat=2)
if(OPSPACE_WERROR)
  target_compile_options(opspace_compile_options INTERFACE -Werror)
endif()
target_compile_definitions(opspace_compile_options INTERFACE
  $<$<NOT:$<CONFIG:Debug>>:EIGEN_NO_DEBUG>)

# A guard that fails the build if NDEBUG ever sneaks back in (P1).
set(OPSPACE_P1_GUARD "${CMAKE_CURRENT_LIST_DIR}/p1_guard.hpp")
