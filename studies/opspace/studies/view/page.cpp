// The viewer's pages (scene.hpp): the bundle and the scenes in one self-contained HTML file.

#include <fstream>
#include <mutex>
#include <sstream>

#include <opspace/errors.hpp>
#include <opspace/io/data_directory.hpp>
#include <opspace/studies/view/scene.hpp>

namespace opspace::studies {
namespace {

std::string escapeHtml(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

}  // namespace

const std::string& viewerBundle() {
  static std::once_flag once;
  static std::string bundle;
  static std::string error;
  std::call_once(once, [] {
    std::filesystem::path path;
    try {
      path = dataDirectory() / "viewer" / "opspace-viewer.js";
    } catch (const std::exception& e) {
      error = std::string("the viewer's bundle: ") + e.what();
      return;
    }
    std::ifstream in(path, std::ios::binary);
    std::ostringstream ss;
    ss << in.rdbuf();
    if (!in || ss.str().empty()) {
      error = "the viewer's bundle " + path.string() +
              " is missing: it is built from studies/viewer with three.js from npm (run `npm ci` in studies/viewer, "
              "or bash .ci/install-deps, then rebuild; docs/viewer.md)";
      return;
    }
    bundle = ss.str();
  });
  if (!error.empty()) throw IoError(error);
  return bundle;
}

std::string viewerElements(const std::string& json) {
  // Inside <script>, "</script" would end the element and "<!--" would change how the HTML
  // parser reads the rest: every '<' (it occurs only inside JSON strings) is written "\u003c".
  std::string safe;
  safe.reserve(json.size());
  for (char c : json) {
    if (c == '<')
      safe += "\\u003c";
    else
      safe += c;
  }
  return "<div class=\"opspace-view\"></div>\n<script type=\"application/json\" class=\"opspace-scene\">" + safe +
         "</script>\n";
}

std::string viewerPage(const std::vector<std::string>& scenes, const std::string& title) {
  const std::string& bundle = viewerBundle();
  std::string html = "<!doctype html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>" + escapeHtml(title) +
                     "</title>\n<meta name=\"generator\" content=\"opspace view\">\n"
                     "<style>body{margin:12px;background:#fff}</style></head><body>\n";
  for (const auto& s : scenes) html += viewerElements(s);
  html += "<script>\n" + bundle + "\n</script>\n</body></html>\n";
  return html;
}

}  // namespace opspace::studies
