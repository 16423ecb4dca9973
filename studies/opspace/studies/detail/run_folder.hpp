#pragma once
// A results folder that appears complete or not at all: files are written into a staging folder
// of this run alone (`<dir>.partial-<pid>-<random>-<host>`), which becomes `<dir>` on commit()
// and is removed if the run throws first.
// Also the provenance pieces every manifest carries.

#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace opspace::studies {

class RunFolder {
 public:
  /// Throws UsageError if `dir` exists already. Files are staged in
  /// `<dir>.partial-<pid>-<random>`, a folder no other run shares; stagings left by processes
  /// that no longer exist are removed.
  explicit RunFolder(std::filesystem::path dir);
  ~RunFolder();
  RunFolder(const RunFolder&) = delete;
  RunFolder& operator=(const RunFolder&) = delete;

  /// A file `name` in the staging folder, kept open by the folder until commit(), which checks it.
  std::ostream& open(const std::string& name);
  /// A whole file `name` in the staging folder (checked on the spot and again by commit()).
  void write(const std::string& name, const std::string& bytes);

  const std::filesystem::path& staging() const { return staging_; }  ///< where the files are written
  const std::filesystem::path& final() const { return final_; }
  /// Closes every file opened here and checks that it was written whole, fsyncs every file of
  /// the staging folder and the folder, and renames it to final(). Throws IoError naming the
  /// file that failed (a full disk), or naming final() when another run created it meanwhile;
  /// then nothing is committed and the staging folder is removed.
  void commit();

 private:
  std::filesystem::path final_, staging_;
  std::vector<std::pair<std::filesystem::path, std::unique_ptr<std::ofstream>>> files_;
  bool committed_ = false;
};

/// Flushes and closes `out`, which wrote `path`, and (with `sync`) fsyncs the file; throws
/// IoError naming the path if any byte may be missing.
void closeChecked(std::ofstream& out, const std::filesystem::path& path, bool sync = true);
/// fsync of a file or a folder; throws IoError naming it.
void syncPath(const std::filesystem::path& path);

/// 64-bit FNV-1a of a file's bytes, hex.
std::string fileHash(const std::string& path);
/// 64-bit FNV-1a of bytes, hex.
std::string textHash(const std::string& bytes);
/// Writes `<dir>/.<name>.<pid>.tmp`, checks and fsyncs it, and renames it over `path`: the file
/// appears whole or not at all. Throws IoError naming the file.
void writeFileAtomically(const std::filesystem::path& path, const std::string& bytes);
/// A string single-quoted for the shell.
std::string shellQuoted(const std::string& s);
/// "2026-12-13T09:41:16Z".
std::string utcStamp();
/// {"opspace_version", "git", "created_utc", and the linked library versions}.
nlohmann::json provenance();

}  // namespace opspace::studies
