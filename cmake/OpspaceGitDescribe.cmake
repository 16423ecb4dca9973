# Run at build time (studies/CMakeLists.txt, target opspace_git_describe): writes OUT, a source
# file defining opspace::detail::gitDescribe() as `git describe --always --dirty` of SOURCE_DIR,
# so that run manifests and --version name the commit that was built, not the one that was
# configured. The file is rewritten only when the text changes, so an unchanged tree relinks
# nothing.
set(describe "unknown")
if(GIT_EXECUTABLE)
  # --no-optional-locks: describing the tree must not take the index lock (a build beside another
  # git command would then describe nothing).
  execute_process(COMMAND ${GIT_EXECUTABLE} --no-optional-locks describe --always --dirty WORKING_DIRECTORY ${SOURCE_DIR}
    OUTPUT_VARIABLE out OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET RESULT_VARIABLE rc)
  if(rc EQUAL 0 AND out)
    set(describe "${out}")
  endif()
endif()
string(REPLACE "\\" "\\\\" describe "${describe}")
string(REPLACE "\"" "\\\"" describe "${describe}")
set(text "// Generated at build time by cmake/OpspaceGitDescribe.cmake; do not edit.\nnamespace opspace::detail {\nconst char* gitDescribe() { return \"${describe}\"; }\n}  // namespace opspace::detail\n")
set(old "")
if(EXISTS "${OUT}")
  file(READ "${OUT}" old)
endif()
if(NOT old STREQUAL text)
  file(WRITE "${OUT}" "${text}")
endif()
