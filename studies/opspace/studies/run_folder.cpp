#include <opspace/studies/detail/run_folder.hpp>

#include <Simbody.h>
#include <sundials/sundials_config.h>

#include <Eigen/Core>
#include <ctime>
#include <fstream>
#include <iomanip>
#include <sstream>

#include <opspace/studies/usage_error.hpp>

namespace opspace::studies {

namespace fs = std::filesystem;

RunFolder::RunFolder(fs::path dir) : final_(std::move(dir)) {
  if (fs::exists(final_)) throw UsageError("--out: '" + final_.string() + "' already exists");
  staging_ = final_;
  staging_ += ".partial";
  fs::remove_all(staging_);
  fs::create_directories(staging_);
}

RunFolder::~RunFolder() {
  if (!committed_) {
    std::error_code ec;
    fs::remove_all(staging_, ec);
  }
}

void RunFolder::commit() {
  fs::rename(staging_, final_);
  committed_ = true;
}

std::string textHash(const std::string& bytes) {
  std::uint64_t h = 1469598103934665603ull;  // FNV-1a 64
  for (char c : bytes) {
    h ^= static_cast<unsigned char>(c);
    h *= 1099511628211ull;
  }
  std::ostringstream s;
  s << std::hex << std::setw(16) << std::setfill('0') << h;
  return s.str();
}

std::string fileHash(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream os;
  os << in.rdbuf();
  return textHash(os.str());
}

void writeFileAtomically(const std::filesystem::path& path, const std::string& bytes) {
  const std::filesystem::path tmp = path.parent_path() / ("." + path.filename().string() + ".tmp");
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << bytes;
    out.flush();
    if (!out) throw std::runtime_error("cannot write " + tmp.string());
  }
  std::filesystem::rename(tmp, path);
}

std::string shellQuoted(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::string utcStamp() {
  const std::time_t now = std::time(nullptr);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
  return stamp;
}

nlohmann::json provenance() {
  std::ostringstream simbody, eigen;
  int major = 0, minor = 0, build = 0;
  SimTK_version_simbody(&major, &minor, &build);  // the library actually loaded
  simbody << major << "." << minor << "." << build;
  eigen << EIGEN_WORLD_VERSION << "." << EIGEN_MAJOR_VERSION << "." << EIGEN_MINOR_VERSION;
  return {{"opspace_version", OPSPACE_VERSION},
          {"git", OPSPACE_GIT_DESCRIBE},
          {"created_utc", utcStamp()},
          {"libraries",
           {{"simbody", simbody.str()},
            {"sundials", SUNDIALS_VERSION},
            {"eigen", eigen.str()},
            {"urdfdom", OPSPACE_URDFDOM_VERSION}}}};
}

}  // namespace opspace::studies
