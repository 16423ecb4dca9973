#pragma once
// What was built: `git describe --always --dirty` of the source tree at build time (generated
// by cmake/OpspaceGitDescribe.cmake at every build, so a manifest never names a stale commit).
// "unknown" outside a git checkout. Internal: not installed.

namespace opspace::detail {
const char* gitDescribe();
}  // namespace opspace::detail
