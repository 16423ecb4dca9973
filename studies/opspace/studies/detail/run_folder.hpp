#pragma once
// A results folder that appears complete or not at all: files are written into
// `<dir>.partial`, which becomes `<dir>` on commit() and is removed if the run throws first.
// Also the provenance pieces every manifest carries.

#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>

namespace opspace::studies {

class RunFolder {
 public:
  /// Throws UsageError if `dir` exists already.
  explicit RunFolder(std::filesystem::path dir);
  ~RunFolder();
  RunFolder(const RunFolder&) = delete;
  RunFolder& operator=(const RunFolder&) = delete;

  const std::filesystem::path& staging() const { return staging_; }  ///< write files here
  const std::filesystem::path& final() const { return final_; }
  void commit();

 private:
  std::filesystem::path final_, staging_;
  bool committed_ = false;
};

/// 64-bit FNV-1a of a file's bytes, hex.
std::string fileHash(const std::string& path);
/// 64-bit FNV-1a of bytes, hex.
std::string textHash(const std::string& bytes);
/// Writes `<dir>/.<name>.tmp` and renames it over `path`: the file appears whole or not at all.
void writeFileAtomically(const std::filesystem::path& path, const std::string& bytes);
/// A string single-quoted for the shell.
std::string shellQuoted(const std::string& s);
/// "2026-12-13T09:41:16Z".
std::string utcStamp();
/// {"opspace_version", "git", "created_utc", and the linked library versions}.
nlohmann::json provenance();

}  // namespace opspace::studies
