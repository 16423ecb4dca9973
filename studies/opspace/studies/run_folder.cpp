#include <opspace/studies/detail/run_folder.hpp>

#include <Simbody.h>
#include <sundials/sundials_config.h>

#include <Eigen/Core>
#include <cerrno>
#include <cstring>
#include <ctime>
#include <random>

#include <fcntl.h>
#include <stdio.h>  // renameat2
#include <signal.h>
#include <unistd.h>
#include <fstream>
#include <iomanip>
#include <sstream>

#include <opspace/errors.hpp>
#include <opspace/studies/usage_error.hpp>
#include <opspace/studies/detail/build_info.hpp>

namespace opspace::studies {

namespace fs = std::filesystem;

namespace {

std::string hostName() {
  char buf[256] = {0};
  if (::gethostname(buf, sizeof buf - 1) != 0) return "unknown";
  return buf;
}

/// The process id in a staging folder's name `<dir>.partial-<pid>-<random>-<host>` when <host>
/// is this one (a pid means nothing on another machine sharing the folder), or -1.
long stagingPid(const std::string& name, const std::string& prefix, const std::string& host) {
  if (name.rfind(prefix, 0) != 0) return -1;
  const std::string rest = name.substr(prefix.size());
  const size_t dash = rest.find('-');
  if (dash == 0 || dash == std::string::npos) return -1;
  const size_t dash2 = rest.find('-', dash + 1);
  if (dash2 == std::string::npos || rest.substr(dash2 + 1) != host) return -1;
  try {
    size_t used = 0;
    const long pid = std::stol(rest.substr(0, dash), &used);
    return used == dash ? pid : -1;
  } catch (const std::exception&) {
    return -1;
  }
}

std::string randomSuffix() {
  std::random_device rd;
  std::ostringstream s;
  s << std::hex << std::setw(8) << std::setfill('0') << rd();
  return s.str();
}

}  // namespace

RunFolder::RunFolder(fs::path dir) : final_(std::move(dir)) {
  const std::string given = final_.string();
  final_ = final_.lexically_normal();
  if (final_.filename().empty()) final_ = final_.parent_path();  // "out/" names "out"
  if (final_.empty() || final_.filename() == "." || final_.filename() == "..")
    throw UsageError("--out: '" + given + "' does not name a new folder");
  if (fs::exists(final_)) throw UsageError("--out: '" + given + "' already exists");
  const fs::path parent = final_.has_parent_path() ? final_.parent_path() : fs::path(".");
  const std::string prefix = final_.filename().string() + ".partial-", host = hostName();
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(parent, ec)) {  // stagings of dead runs on this host
    const long pid = stagingPid(entry.path().filename().string(), prefix, host);
    if (pid > 0 && ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH) fs::remove_all(entry.path(), ec);
  }
  staging_ = final_;
  staging_ += ".partial-" + std::to_string(::getpid()) + "-" + randomSuffix() + "-" + host;
  fs::create_directories(staging_);
}

RunFolder::~RunFolder() {
  if (!committed_) {
    files_.clear();
    std::error_code ec;
    fs::remove_all(staging_, ec);
  }
}

std::ostream& RunFolder::open(const std::string& name) {
  const fs::path path = staging_ / name;
  auto out = std::make_unique<std::ofstream>(path, std::ios::binary | std::ios::trunc);
  if (!*out) throw IoError("cannot create " + path.string());
  files_.emplace_back(path, std::move(out));
  return *files_.back().second;
}

void RunFolder::write(const std::string& name, const std::string& bytes) {
  std::ostream& out = open(name);
  errno = 0;
  out << bytes;
  out.flush();
  if (!out)
    throw IoError(final_.string() + ": cannot write " + name + " (" + (errno ? std::strerror(errno) : "an I/O error") +
                  "); nothing was committed");
}

void RunFolder::commit() {
  try {
    for (auto& [path, out] : files_) closeChecked(*out, path);
    files_.clear();
    for (const auto& entry : fs::recursive_directory_iterator(staging_))  // also what other programs wrote here
      if (entry.is_regular_file()) syncPath(entry.path());
    syncPath(staging_);
  } catch (const IoError& e) {
    throw IoError(final_.string() + ": " + e.what() + "; nothing was committed");
  } catch (const fs::filesystem_error& e) {  // the staging folder went away under us
    throw IoError(final_.string() + ": " + e.what() + "; nothing was committed");
  }
  // RENAME_NOREPLACE: even an empty folder created meanwhile is not replaced.
  int rc = ::renameat2(AT_FDCWD, staging_.c_str(), AT_FDCWD, final_.c_str(), RENAME_NOREPLACE);
  if (rc != 0 && errno == EINVAL) rc = ::rename(staging_.c_str(), final_.c_str());  // a file system without it
  if (rc != 0) {
    const int err = errno;
    if (err == EEXIST || err == ENOTEMPTY || fs::exists(final_))
      throw IoError("--out: '" + final_.string() + "' was created by another run while this one ran; this run's results are not kept");
    throw IoError("cannot rename " + staging_.string() + " to " + final_.string() + ": " + std::strerror(err));
  }
  committed_ = true;
  // The rename is done; syncing the parent folder is best effort (the results are complete).
  try {
    syncPath(final_.has_parent_path() ? final_.parent_path() : fs::path("."));
  } catch (const IoError&) {
  }
}

void closeChecked(std::ofstream& out, const fs::path& path, bool sync) {
  const bool written = static_cast<bool>(out);  // false: an earlier write already failed
  errno = 0;
  out.flush();
  const bool flushed = static_cast<bool>(out);
  const int flush_errno = errno;
  errno = 0;
  out.close();
  const int close_errno = errno;
  if (!written || !flushed || !out) {
    const int err = flush_errno ? flush_errno : close_errno;
    throw IoError("cannot write " + path.string() + " (" + (err ? std::strerror(err) : "an I/O error; the disk may be full") +
                  "): the file is incomplete");
  }
  if (sync) syncPath(path);
}

void syncPath(const fs::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw IoError("cannot open " + path.string() + " to sync it (" + std::strerror(errno) + ")");
  const int rc = ::fsync(fd);
  const int err = errno;
  ::close(fd);
  if (rc != 0 && err != EINVAL)  // EINVAL: a file system without fsync (nothing to wait for)
    throw IoError("cannot sync " + path.string() + " (" + std::strerror(err) + ")");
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
  const std::filesystem::path tmp =
      path.parent_path() / ("." + path.filename().string() + "." + std::to_string(::getpid()) + ".tmp");
  try {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw IoError("cannot create " + tmp.string() + " (" + std::strerror(errno) + ")");
    out << bytes;
    closeChecked(out, tmp);
    std::error_code ec;
    std::filesystem::rename(tmp, path, ec);
    if (ec) throw IoError("cannot rename " + tmp.string() + " to " + path.string() + ": " + ec.message());
  } catch (...) {
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    throw;
  }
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
          {"git", opspace::detail::gitDescribe()},
          {"created_utc", utcStamp()},
          {"libraries",
           {{"simbody", simbody.str()},
            {"sundials", SUNDIALS_VERSION},
            {"eigen", eigen.str()},
            {"urdfdom", OPSPACE_URDFDOM_VERSION}}}};
}

}  // namespace opspace::studies
