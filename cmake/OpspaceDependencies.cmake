# Every third-party package, found once. Targets are linked by the modules that need them.
find_package(Simbody 3.7 REQUIRED CONFIG)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
# urdfdom: no version (Debian ships no version file).
find_package(urdfdom REQUIRED CONFIG)
find_package(console_bridge REQUIRED CONFIG)
find_package(SUNDIALS 6.4 REQUIRED CONFIG COMPONENTS cvode ida arkode)
find_package(nlohmann_json 3.10 REQUIRED CONFIG)
find_package(CLI11 2.0 REQUIRED CONFIG)
find_package(tinyxml2 REQUIRED CONFIG)
find_package(tomlplusplus 3 REQUIRED CONFIG)
# zlib: the CRC-32 of a study chunk (its checksum line).
find_package(ZLIB REQUIRED)

# P2: libSimTKmath exports an old bundled SUNDIALS. Link SUNDIALS statically and hide its
# symbols so both CVODE and Simbody's own integrators bind to their own code.
add_library(opspace_sundials INTERFACE)
target_link_libraries(opspace_sundials INTERFACE
  SUNDIALS::cvode_static SUNDIALS::ida_static SUNDIALS::arkode_static)
if(NOT CMAKE_CXX_FLAGS MATCHES "-fsanitize")
  target_link_options(opspace_sundials INTERFACE "LINKER:--exclude-libs,ALL")
else()
  # A sanitizer build (.ci/sanitize) links the sanitizer runtime as static archives too; ALL would
  # hide its operator new and delete from the rest of the program. Name SUNDIALS' archives.
  target_link_options(opspace_sundials INTERFACE
    "LINKER:--exclude-libs,$<TARGET_FILE_NAME:SUNDIALS::cvode_static>:$<TARGET_FILE_NAME:SUNDIALS::ida_static>:$<TARGET_FILE_NAME:SUNDIALS::arkode_static>")
endif()

# Simbody's exported targets carry no include directory of their own on Debian (the installed
# package adds it in opspaceConfig.cmake, after finding Simbody on the consumer's machine).
# P1: Debian built Simbody without NDEBUG, and SimTK::CacheEntryInfo (and others) change layout
# with it, so a translation unit that sees Simbody's headers with -DNDEBUG crashes inside
# realizeTopology(). -UNDEBUG comes after the build type's -DNDEBUG on the command line, and it
# travels to every target that links opspace::simbody, a consumer's too (docs/install.md).
add_library(opspace_simbody INTERFACE)
set_target_properties(opspace_simbody PROPERTIES EXPORT_NAME simbody)
target_include_directories(opspace_simbody SYSTEM INTERFACE $<BUILD_INTERFACE:${Simbody_INCLUDE_DIR}>)
target_link_libraries(opspace_simbody INTERFACE SimTKsimbody SimTKmath SimTKcommon)
target_compile_options(opspace_simbody INTERFACE -UNDEBUG)
