# libFuzzer targets (docs/reliability.md "Fuzzing"): an optional clang build,
#   CC=clang CXX=clang++ cmake -S . -B build-fuzz -DOPSPACE_BUILD_FUZZERS=ON \
#     -DCMAKE_CXX_FLAGS="-fsanitize=address,undefined,fuzzer-no-link"
# (.ci/sanitize is that build). Each target links -fsanitize=fuzzer; tests/fuzz/run_fuzzers.sh
# runs them on the seed corpora (the shipped files) with the dictionaries.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "OPSPACE_BUILD_FUZZERS needs clang (libFuzzer): configure with CXX=clang++")
endif()
function(opspace_fuzzer name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN} opspace_compile_options)
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endfunction()
opspace_fuzzer(fuzz_urdf opspace::toolkit)
opspace_fuzzer(fuzz_scenario opspace::studies)
opspace_fuzzer(fuzz_study_spec opspace::studies)
opspace_fuzzer(fuzz_cli opspace_cli)
