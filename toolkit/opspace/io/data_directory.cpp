#include <opspace/io/data_directory.hpp>

#include <dlfcn.h>

#include <cstdlib>
#include <stdexcept>

#include <opspace/errors.hpp>

namespace opspace {
namespace fs = std::filesystem;

namespace {
constexpr const char* kMarker = "systems/robots.toml";

// The folder holding the shared library this function is compiled into.
fs::path libraryDirectory() {
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&libraryDirectory), &info) == 0 || info.dli_fname == nullptr) return {};
  std::error_code ec;
  const fs::path lib = fs::canonical(fs::path(info.dli_fname), ec);
  return ec ? fs::path(info.dli_fname).parent_path() : lib.parent_path();
}
}  // namespace

fs::path dataDirectory() {
  if (const char* env = std::getenv("OPSPACE_DATA_DIR"); env && *env) {
    const fs::path dir(env);
    if (!fs::is_regular_file(dir / kMarker))
      throw BadInput("OPSPACE_DATA_DIR='" + dir.string() + "' is not an opspace data folder (no " + kMarker + " in it)");
    return dir;
  }
  const fs::path lib = libraryDirectory();
  const fs::path candidate = (lib / ".." / "share" / "opspace").lexically_normal();
  if (!lib.empty() && fs::is_regular_file(candidate / kMarker)) return candidate;
  throw std::runtime_error("opspace: no data folder found: searched $OPSPACE_DATA_DIR (unset) and '" + candidate.string() +
                           "' (beside the library " + lib.string() +
                           "); reinstall opspace or set OPSPACE_DATA_DIR to a folder holding " + kMarker);
}

fs::path dataPath(const std::string& relative) {
  const fs::path p = dataDirectory() / relative;
  if (!fs::exists(p)) throw std::runtime_error("opspace: data file '" + p.string() + "' is missing");
  return p;
}

}  // namespace opspace
