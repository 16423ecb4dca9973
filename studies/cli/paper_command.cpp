// `opspace paper`: the main job (issue #9). Reproduces the paper's claims on the shipped
// systems and writes notebooks-data/paper/<run-id>/ (complete or not at all):
//   report.md        a pass/fail table with one row per claim, the evidence, the command that
//                    reproduces it, and the figures inline
//   report.html      the same as one self-contained page (figures embedded), with each
//                    claim's judged checks
//   tables.tex       the claim table and the checks table for a paper (booktabs, longtable)
//   claims.json      the same, machine-readable
//   manifest.json    settings, provenance, host, times
//   <step>/          each step's own outputs (CSV, manifests, figures); logs/ its console
// The steps run the other subcommands as child processes (the same executable) and the
// studies in process. Defaults finish in a few minutes on 2 cores; --full runs the large
// sweeps. Exit 0 when every claim holds, 1 when one fails, 2 for bad arguments.

#include <limits>
#include <CLI/CLI.hpp>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <iterator>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <tuple>

#include <nlohmann/json.hpp>

#include <opspace/studies/csv_table.hpp>
#include <opspace/io/data_directory.hpp>
#include "cli_common.hpp"
#include "inspect_command.hpp"
#include <opspace/studies/detail/run_folder.hpp>
#include <opspace/systems/system_registry.hpp>
#include <opspace/studies/paper/claims.hpp>
#include <opspace/studies/paper/figure_data.hpp>
#include <opspace/studies/study_runner.hpp>
#include <opspace/studies/study_spec.hpp>
#include <opspace/studies/usage_error.hpp>
#include <opspace/studies/view/scene.hpp>
#include <opspace/systems/macro_mini_systems.hpp>
#include <opspace/systems/multi_arm_systems.hpp>
#include <opspace/systems/shipped_robots.hpp>

namespace opspace::studies::cli {
namespace {

namespace fs = std::filesystem;

struct PaperArgs {
  std::string out, out_root = "notebooks-data", run_id;
  std::vector<std::string> systems_files;
  bool full = false, quiet = false;
  int threads = 0;
};

struct Claim {
  std::string id, section, statement;
  bool pass = false;
  std::string evidence, command;
  std::string details;               ///< the console tables of the step (report code block)
  std::vector<std::string> figures;  ///< relative to the paper folder
  std::vector<paper::ClaimCheck> checks;  ///< the judged checks (tables.tex)
  double seconds = 0;
};

std::string fixed(double v, int digits = 3) {
  std::ostringstream os;
  os.precision(digits);
  os << v;
  return os.str();
}

class Paper {
 public:
  Paper(fs::path staging, const PaperArgs& a) : dir_(std::move(staging)), a_(a) {
    self_ = fs::read_symlink("/proc/self/exe").string();
    fs::create_directories(dir_ / "logs");
  }

  /// Runs `opspace <args>` with its console in logs/<name>.log; returns the exit code.
  int sub(const std::string& name, const std::string& args) {
    const std::string log = (dir_ / "logs" / (name + ".log")).string();
    const std::string cmd = shellQuoted(self_) + " " + args + " > " + shellQuoted(log) + " 2>&1";
    const int rc = std::system(cmd.c_str());
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : 128;
  }
  /// Runs a shell command with its console in logs/<name>.log; returns the exit code.
  int system(const std::string& name, const std::string& command) {
    const std::string log = (dir_ / "logs" / (name + ".log")).string();
    const int rc = std::system((command + " > " + shellQuoted(log) + " 2>&1").c_str());
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : 128;
  }
  /// The step's verdict line ("result: ..."), or its last line.
  std::string resultLine(const std::string& name) const {
    std::ifstream in(dir_ / "logs" / (name + ".log"));
    std::string line, last, result;
    while (std::getline(in, line)) {
      if (!line.empty()) last = line;
      const auto at = line.find("result:");
      if (at != std::string::npos) result = line.substr(at);
    }
    return result.empty() ? last : result;
  }
  /// The step's console without progress and "wrote" lines.
  std::string table(const std::string& name) const {
    std::ifstream in(dir_ / "logs" / (name + ".log"));
    std::string line, out;
    while (std::getline(in, line))
      if (line.rfind("wrote ", 0) != 0 && line.find("samples/s") == std::string::npos) out += line + "\n";
    return out;
  }
  fs::path path(const std::string& rel) const { return dir_ / rel; }
  void progress(const std::string& what) const {
    if (!a_.quiet) std::cerr << "opspace paper: " << what << "\n";
  }
  /// A built-in study into studies/, with `samples` (0: the spec's).
  fs::path study(const std::string& name, long samples) {
    StudyRunOptions o;
    o.out_root = dir_ / "studies";
    o.run_id = "run";
    o.threads = a_.threads;
    o.quiet = true;
    o.samples = samples;
    return runStudy(parseStudySpec(resolveStudySpec(name)), o).folder;
  }
  std::string rel(const fs::path& p) const { return fs::relative(p, dir_).string(); }

 private:
  fs::path dir_;
  PaperArgs a_;
  std::string self_;
};

double median(std::vector<double> v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

std::string reportMarkdown(const std::vector<Claim>& claims, const nlohmann::json& manifest) {
  std::ostringstream md;
  long passed = std::count_if(claims.begin(), claims.end(), [](const Claim& c) { return c.pass; });
  md << "# opspace: the paper's claims, reproduced\n\n"
     << "O. Khatib, *The Operational Space Framework*, JSME Int. J. C 36(3), 1993. Section numbers refer to it.\n\n"
     << "- opspace " << manifest["provenance"]["opspace_version"].get<std::string>() << ", git "
     << manifest["provenance"]["git"].get<std::string>() << "; host " << manifest["host"].get<std::string>() << "\n"
     << "- started " << manifest["started_utc"].get<std::string>() << ", finished " << manifest["finished_utc"].get<std::string>()
     << "; mode " << manifest["mode"].get<std::string>() << "\n"
     << "- **" << passed << " of " << claims.size() << " claims hold.**\n\n"
     << "| # | claim | section | verdict | evidence | time (s) |\n|---|---|---|---|---|---|\n";
  for (size_t i = 0; i < claims.size(); ++i) {
    const Claim& c = claims[i];
    md << "| " << i + 1 << " | " << c.statement << " | " << c.section << " | " << (c.pass ? "PASS" : "**FAIL**") << " | " << c.evidence
       << " | " << fixed(c.seconds, 2) << " |\n";
  }
  md << "\n";
  for (size_t i = 0; i < claims.size(); ++i) {
    const Claim& c = claims[i];
    md << "## " << i + 1 << ". " << c.statement << "\n\n"
       << "Section " << c.section << ". Verdict: **" << (c.pass ? "PASS" : "FAIL") << "**. " << c.evidence << "\n\n"
       << "Reproduce: `" << c.command << "`\n\n";
    if (!c.details.empty()) md << "```\n" << c.details << "```\n\n";
    for (const auto& f : c.figures) md << "![" << c.id << "](" << f << ")\n\n";
  }
  return md.str();
}

std::string htmlEscape(const std::string& s) {
  std::string out;
  for (char ch : s) {
    switch (ch) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += ch;
    }
  }
  return out;
}

std::string base64(const std::string& bytes) {
  static const char* table = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const unsigned v = (static_cast<unsigned char>(bytes[i]) << 16) | (static_cast<unsigned char>(bytes[i + 1]) << 8) |
                       static_cast<unsigned char>(bytes[i + 2]);
    for (int k = 3; k >= 0; --k) out += table[(v >> (6 * k)) & 63];
  }
  if (i < bytes.size()) {
    const bool two = i + 1 < bytes.size();
    const unsigned v = (static_cast<unsigned char>(bytes[i]) << 16) | (two ? static_cast<unsigned char>(bytes[i + 1]) << 8 : 0u);
    out += table[(v >> 18) & 63];
    out += table[(v >> 12) & 63];
    out += two ? table[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

/// report.html: the report as one self-contained page (figures embedded as data URIs, no
/// external file, script or font), so that it opens offline and can be mailed as it is.
/// The 3-D views the report embeds (docs/viewer.md), by claim: scene JSON texts; `missing` says
/// why there are none (the viewer's bundle not built).
struct ReportViews {
  std::map<std::string, std::vector<std::string>> by_claim;
  std::string missing;
};

std::string reportHtml(const std::vector<Claim>& claims, const nlohmann::json& manifest, const fs::path& folder,
                       const ReportViews& views) {
  std::ostringstream h;
  const long passed = std::count_if(claims.begin(), claims.end(), [](const Claim& c) { return c.pass; });
  h << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>opspace: the paper's claims, reproduced</title>\n"
    << "<style>\nbody{font-family:sans-serif;max-width:70em;margin:2em auto;padding:0 1em;line-height:1.4}\n"
    << "table{border-collapse:collapse;font-size:90%}td,th{border:1px solid #bbb;padding:0.3em 0.5em;vertical-align:top}\n"
    << "th{background:#eee}.pass{color:#060;font-weight:bold}.fail{color:#b00;font-weight:bold}\n"
    << "pre{background:#f6f6f6;padding:0.5em;overflow-x:auto;font-size:85%}img{max-width:100%}code{background:#f2f2f2}\n</style>\n</head>\n<body>\n"
    << "<h1>opspace: the paper's claims, reproduced</h1>\n"
    << "<p>O. Khatib, <em>The Operational Space Framework</em>, JSME Int. J. C 36(3), 1993. Section numbers refer to it.</p>\n<ul>\n"
    << "<li>opspace " << htmlEscape(manifest["provenance"]["opspace_version"].get<std::string>()) << ", git "
    << htmlEscape(manifest["provenance"]["git"].get<std::string>()) << "; host " << htmlEscape(manifest["host"].get<std::string>()) << "</li>\n"
    << "<li>started " << htmlEscape(manifest["started_utc"].get<std::string>()) << ", finished "
    << htmlEscape(manifest["finished_utc"].get<std::string>()) << "; mode " << htmlEscape(manifest["mode"].get<std::string>()) << "</li>\n"
    << "<li><strong>" << passed << " of " << claims.size() << " claims hold.</strong></li>\n</ul>\n"
    << "<table>\n<tr><th>#</th><th>claim</th><th>section</th><th>verdict</th><th>evidence</th><th>time (s)</th></tr>\n";
  for (size_t i = 0; i < claims.size(); ++i) {
    const Claim& c = claims[i];
    h << "<tr><td>" << i + 1 << "</td><td><a href=\"#" << htmlEscape(c.id) << "\">" << htmlEscape(c.statement) << "</a></td><td>"
      << htmlEscape(c.section) << "</td><td class=\"" << (c.pass ? "pass\">PASS" : "fail\">FAIL") << "</td><td>" << htmlEscape(c.evidence)
      << "</td><td>" << fixed(c.seconds, 2) << "</td></tr>\n";
  }
  h << "</table>\n";
  for (size_t i = 0; i < claims.size(); ++i) {
    const Claim& c = claims[i];
    h << "<h2 id=\"" << htmlEscape(c.id) << "\">" << i + 1 << ". " << htmlEscape(c.statement) << "</h2>\n<p>Section " << htmlEscape(c.section)
      << ". Verdict: <span class=\"" << (c.pass ? "pass\">PASS" : "fail\">FAIL") << "</span>. " << htmlEscape(c.evidence) << "</p>\n"
      << "<p>Reproduce: <code>" << htmlEscape(c.command) << "</code></p>\n";
    if (!c.checks.empty()) {
      h << "<table>\n<tr><th>check</th><th>what is compared</th><th>samples</th><th>failed</th><th>worst residual / tolerance</th><th>where</th></tr>\n";
      for (const auto& k : c.checks)
        h << "<tr><td><code>" << htmlEscape(k.name) << "</code></td><td>" << htmlEscape(k.what) << "</td><td>" << k.evaluated << "</td><td>"
          << k.failed << "</td><td class=\"" << (k.pass() ? "pass" : "fail") << "\">" << fixed(k.worst_ratio) << "</td><td>"
          << htmlEscape(k.worst_at) << "</td></tr>\n";
      h << "</table>\n";
    }
    if (!c.details.empty()) h << "<pre>" << htmlEscape(c.details) << "</pre>\n";
    for (const auto& f : c.figures) {
      std::ifstream in(folder / f, std::ios::binary);
      const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      if (bytes.empty()) {
        h << "<p>(figure " << htmlEscape(f) << " missing)</p>\n";
        continue;
      }
      h << "<figure><img alt=\"" << htmlEscape(c.id) << "\" src=\"data:image/png;base64," << base64(bytes) << "\"><figcaption>" << htmlEscape(f)
        << "</figcaption></figure>\n";
    }
    const auto v = views.by_claim.find(c.id);
    if (v != views.by_claim.end())
      for (const std::string& scene : v->second)
        h << "<p>3-D view (drag to orbit, scroll to zoom; views/" << htmlEscape(c.id) << "*.json):</p>\n" << viewerElements(scene);
  }
  if (!views.missing.empty()) h << "<p>3-D views: not in this report (" << htmlEscape(views.missing) << ").</p>\n";
  if (!views.by_claim.empty()) h << "<script>\n" << viewerBundle() << "\n</script>\n";
  h << "</body>\n</html>\n";
  return h.str();
}

std::string texEscape(const std::string& s) {
  std::string out;
  for (char ch : s) {
    switch (ch) {
      case '\\': out += "\\textbackslash{}"; break;
      case '{': out += "\\{"; break;
      case '}': out += "\\}"; break;
      case '$': out += "\\$"; break;
      case '&': out += "\\&"; break;
      case '#': out += "\\#"; break;
      case '^': out += "\\textasciicircum{}"; break;
      case '_': out += "\\_"; break;
      case '%': out += "\\%"; break;
      case '~': out += "\\textasciitilde{}"; break;
      case '<': out += "\\textless{}"; break;
      case '>': out += "\\textgreater{}"; break;
      case '|': out += "\\textbar{}"; break;
      default: out += ch;
    }
  }
  return out;
}

/// tables.tex: the claim table and the judged checks, for \input into a paper (needs the
/// booktabs and longtable packages).
std::string tablesTex(const std::vector<Claim>& claims, const nlohmann::json& manifest) {
  std::ostringstream t;
  t << "% opspace paper: the claim table and the judged checks (" << manifest["mode"].get<std::string>() << " run, opspace "
    << manifest["provenance"]["opspace_version"].get<std::string>() << ", git " << manifest["provenance"]["git"].get<std::string>() << ", "
    << manifest["finished_utc"].get<std::string>() << ").\n"
    << "% \\input{tables.tex} in a document with \\usepackage{booktabs,longtable}.\n"
    << "\\begin{table}[htbp]\n\\centering\\small\n"
    << "\\caption{The claims of Khatib's operational space framework reproduced by opspace.}\n\\label{tab:opspace-claims}\n"
    << "\\begin{tabular}{r p{0.58\\linewidth} l l r}\n\\toprule\n\\# & Claim & Sec. & Verdict & Time (s) \\\\\n\\midrule\n";
  for (size_t i = 0; i < claims.size(); ++i) {
    const Claim& c = claims[i];
    t << i + 1 << " & " << texEscape(c.statement) << " & " << texEscape(c.section) << " & " << (c.pass ? "holds" : "\\textbf{fails}") << " & "
      << fixed(c.seconds, 2) << " \\\\\n";
  }
  t << "\\bottomrule\n\\end{tabular}\n\\end{table}\n\n"
    << "\\begin{longtable}{l l r r r}\n\\caption{The judged checks: the worst residual over the samples as a fraction of its "
       "tolerance (a check holds at 1 or below).}\\label{tab:opspace-checks}\\\\\n"
    << "\\toprule\nClaim & Check & Samples & Failed & Worst / tol. \\\\\n\\midrule\n\\endfirsthead\n"
    << "\\toprule\nClaim & Check & Samples & Failed & Worst / tol. \\\\\n\\midrule\n\\endhead\n\\bottomrule\n\\endfoot\n";
  for (const Claim& c : claims)
    for (const auto& k : c.checks) {
      char ratio[32];
      std::snprintf(ratio, sizeof ratio, "%.2g", k.worst_ratio);
      t << texEscape(c.id) << " & " << texEscape(k.name) << " & " << k.evaluated << " & " << k.failed << " & " << ratio << " \\\\\n";
    }
  t << "\\end{longtable}\n";
  return t.str();
}

int runPaper(const PaperArgs& a) {
  if (a.threads < 0) throw UsageError("--threads must be >= 0");
  const std::string run_id = a.run_id.empty() ? utcStamp() + (a.full ? "-full" : "") : a.run_id;
  if (run_id.find('/') != std::string::npos) throw UsageError("--run-id: a folder name without '/'");
  const std::vector<std::string> systems_files = SystemRegistry::withFiles(a.systems_files).userFiles();  // bad: exit 2, nothing written
  RunFolder folder(a.out.empty() ? fs::path(a.out_root) / "paper" / run_id : fs::path(a.out));
  Paper p(folder.staging(), a);
  const std::string started = utcStamp();
  std::vector<Claim> claims;
  // A claim: its id, section and statement come from the library's registry (paper::registeredClaim,
  // the same the ClaimResult carries); the body may add a study's evidence and figures.
  auto timed = [&](const std::string& id, const std::function<void(Claim&)>& body) {
    const paper::RegisteredClaim& r = paper::registeredClaim(id);
    Claim c;
    c.id = r.id;
    c.section = r.section;
    c.statement = r.statement;
    p.progress(c.statement);
    const auto t0 = std::chrono::steady_clock::now();
    try {
      body(c);
    } catch (const std::exception& e) {
      c.pass = false;
      c.evidence = std::string("error: ") + e.what();
    }
    c.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    for (size_t at; (at = c.evidence.find(folder.staging().string())) != std::string::npos;)  // name the final folder
      c.evidence.replace(at, folder.staging().string().size(), folder.final().string());
    claims.push_back(c);
  };
  const bool full = a.full;

  paper::ClaimOptions claim_options;
  claim_options.systems_files = systems_files;
  claim_options.samples = full ? 200 : 20;
  claim_options.grid = full ? 15 : 8;
  const paper::PaperImplementation product = paper::PaperImplementation::product();
  // A claim evaluated by the library (studies/opspace/studies/paper), the same function the
  // mutation tests run with wrong implementations.
  auto adopt = [](Claim& c, const paper::ClaimResult& r) {
    c.pass = r.pass;
    c.evidence = r.evidence;
    c.command = r.command;
    c.details = r.details;
    c.figures = r.figures;
    c.checks = r.checks;
  };
  timed("identities", [&](Claim& c) { adopt(c, paper::identitiesClaim(product, claim_options)); });
  timed("theorem1", [&](Claim& c) {
          adopt(c, paper::theorem1Claim(product, claim_options));
          const fs::path s = p.study("theorem1_panda", full ? 0 : 1000);
          const CsvTable t = readCsvTable((s / "samples.csv").string());
          long regular = 0, passed = 0;
          double leak = std::numeric_limits<double>::infinity();
          for (size_t i = 0; i < t.rows.size(); ++i)
            if (t.at(i, "singular") == 0.0) {
              ++regular;
              passed += t.at(i, "passed") == 1.0;
              leak = std::min(leak, t.at(i, "eq20_pseudo_inverse"));
            }
          c.pass = c.pass && passed == regular && regular > 0;
          c.evidence += "; Panda study: holds at " + std::to_string(passed) + " of " + std::to_string(regular) +
                        " regular Halton samples, the pseudo-inverse leaks at least " + fixed(leak);
          c.command += "; opspace study run theorem1_panda";
          c.figures.push_back(p.rel(s / "theorem1_panda.png"));
        });
  timed("invariance", [&](Claim& c) { adopt(c, paper::invarianceClaim(product, claim_options)); });
  timed("theorem2", [&](Claim& c) {
          adopt(c, paper::theorem2Claim(product, claim_options));
          const fs::path s = p.study("theorem2_margins", full ? 0 : 4000);
          const CsvTable t = readCsvTable((s / "samples.csv").string());
          const std::vector<double> holds = t.values("holds"), worst = t.values("worst_margin");
          const long held = static_cast<long>(std::count(holds.begin(), holds.end(), 1.0));
          c.pass = c.pass && held == static_cast<long>(holds.size());
          c.evidence += "; spatial 3R on PUMA study (block route): holds at " + std::to_string(held) + " of " +
                        std::to_string(holds.size()) + " Halton samples, smallest margin " +
                        fixed(*std::min_element(worst.begin(), worst.end())) + ", median " + fixed(median(worst));
          c.command += "; opspace study run theorem2_margins";
          c.figures.push_back(p.rel(s / "theorem2_margins.png"));
        });
  timed("mass_ratio", [&](Claim& c) {
          adopt(c, paper::massRatioClaim(product, claim_options));
          const fs::path s = p.study("theorem2_mass_ratio", full ? 0 : 500);
          const CsvTable t = readCsvTable((s / "samples.csv").string());
          const std::vector<double> holds = t.values("holds"), scale = t.values("param_mini_mass_scale"), worst = t.values("worst_margin");
          const long held = static_cast<long>(std::count(holds.begin(), holds.end(), 1.0));
          std::vector<double> at_small, at_large;
          for (size_t i = 0; i < scale.size(); ++i) (scale[i] <= 0.011 ? at_small : scale[i] >= 99 ? at_large : at_small).push_back(worst[i]);
          c.pass = c.pass && held == static_cast<long>(holds.size());
          c.evidence += "; study (block route): holds at " + std::to_string(held) + " of " + std::to_string(holds.size()) +
                        " samples; median worst margin " + fixed(median(at_small)) + " at x0.01 against " + fixed(median(at_large)) + " at x100";
          c.figures.push_back(p.rel(s / "theorem2_mass_ratio.png"));
        });
  timed("theorem3", [&](Claim& c) {
          adopt(c, paper::theorem3Claim(product, claim_options));
          const fs::path s = p.study("theorem3_grasp_width", full ? 0 : 60);
          const CsvTable t = readCsvTable((s / "samples.csv").string());
          const std::vector<double> holds = t.values("holds"), reached = t.values("reached");
          const long held = static_cast<long>(std::count(holds.begin(), holds.end(), 1.0));
          const long got = static_cast<long>(std::count(reached.begin(), reached.end(), 1.0));
          c.pass = c.pass && held == got && got > 0;
          c.evidence += "; over the grasp width x0.8 .. x1.2 (study): holds at " + std::to_string(held) + " of " + std::to_string(got) +
                        " reached poses (" + std::to_string(static_cast<long>(reached.size()) - got) + " unreachable)";
          c.command += "; opspace study run theorem3_grasp_width";
          c.figures.push_back(p.rel(s / "theorem3_grasp_width.png"));
        });
  timed("ellipses", [&](Claim& c) {
          adopt(c, paper::ellipsesClaim(product, claim_options));
          for (const char* name : {"planar_2r_ellipses", "puma_ellipses"}) {
            const fs::path s = p.study(name, 0);
            c.figures.push_back(p.rel(s / (std::string(name) + ".png")));
          }
        });
  timed("anisotropy", [&](Claim& c) {
          adopt(c, paper::anisotropyClaim(product, claim_options));
          const fs::path s = p.study("puma_anisotropy", full ? 0 : 5000);
          c.figures.push_back(p.rel(s / "puma_anisotropy.png"));
        });
  timed("panda_lambda", [&](Claim& c) {
          adopt(c, paper::pandaLambdaClaim(product, claim_options));
          const fs::path s = p.study("panda_lambda_eigenvalues", full ? 0 : 5000);
          const CsvTable t = readCsvTable((s / "samples.csv").string());
          long bad = 0;
          for (const auto& col : t.header)
            if (col.rfind("lambda_", 0) == 0)
              for (double l : t.values(col)) bad += !(l > 0 && std::isfinite(l));
          c.pass = c.pass && bad == 0;
          c.evidence += "; eigenvalue study: " + std::to_string(t.rows.size()) + " configurations, " + std::to_string(bad) +
                        " eigenvalues not positive and finite";
          c.figures.push_back(p.rel(s / "panda_lambda_eigenvalues.png"));
        });
  // Control claims: runs of the shipped scenarios (CVODE), written to scenarios/<run>/.
  paper::ClaimOptions control_options = claim_options;
  control_options.full = full;
  control_options.scenario_folder = p.path("scenarios");
  timed("tracking", [&](Claim& c) { adopt(c, paper::trackingClaim(product, control_options)); });
  timed("singularity", [&](Claim& c) { adopt(c, paper::singularityClaim(product, control_options)); });
  timed("dextrous", [&](Claim& c) { adopt(c, paper::dextrousClaim(product, control_options)); });
  timed("augmented", [&](Claim& c) { adopt(c, paper::augmentedClaim(product, control_options)); });
  timed("leakage", [&](Claim& c) { adopt(c, paper::leakageClaim(product, claim_options)); });
  timed("force", [&](Claim& c) { adopt(c, paper::forceClaim(product, control_options)); });
  timed("two_rate", [&](Claim& c) { adopt(c, paper::twoRateClaim(product, control_options)); });
  // Every claim's judged samples (checks.csv: claim, check, residual / tolerance) and their
  // figure, checks/<claim>.png: how close to its tolerance each check came, sample by sample.
  {
    std::ostringstream csv;
    csv << "claim,check,ratio\n";
    csv.precision(6);
    for (const Claim& c : claims)
      for (const auto& k : c.checks)
        for (double r : k.ratios) csv << c.id << "," << k.name << "," << (std::isfinite(r) ? r : std::numeric_limits<double>::infinity()) << "\n";
    folder.write("checks.csv", csv.str());
    p.progress("figures of the judged checks");
    const int rc = p.system("plot_claim_checks", "/usr/bin/python3 " + shellQuoted((dataDirectory() / "studies" / "plots" / "plot_claim_checks.py").string()) +
                                                     " " + shellQuoted(folder.staging().string()));
    for (Claim& c : claims) {
      const fs::path png = folder.staging() / "checks" / (c.id + ".png");
      if (c.checks.empty()) continue;
      if (rc == 0 && fs::exists(png))
        c.figures.insert(c.figures.begin(), p.rel(png));
      else
        c.evidence += " (its checks figure could not be drawn: logs/plot_claim_checks.log)";
    }
  }
  // The control claims' figures: error against time with the bounds, torques against their limits.
  {
    p.progress("figures of the control claims");
    const fs::path scenarios = p.path("scenarios");
    const int rc = p.system("plot_claim_runs", "/usr/bin/python3 " + shellQuoted((dataDirectory() / "studies" / "plots" / "plot_claim_runs.py").string()) +
                                                   " " + shellQuoted(scenarios.string()));
    for (Claim& c : claims) {
      if (c.id != "tracking" && c.id != "singularity" && c.id != "dextrous" && c.id != "augmented" && c.id != "force" &&
          c.id != "two_rate")
        continue;
      const fs::path png = scenarios / (c.id + ".png");
      if (rc == 0 && fs::exists(png))
        c.figures.push_back(p.rel(png));
      else
        c.evidence += " (its figure could not be drawn: logs/plot_claim_runs.log)";
    }
  }
  // The reviewer figures no study draws (studies/opspace/studies/paper/figure_data.hpp): the classic
  // inertia ellipses with the arms drawn (claim ellipses) and Theorem 3's Lambda_L, Lambda_i and
  // Lambda_+ side by side (claim theorem3); figures/<name>.json holds what each draws.
  {
    p.progress("the inertia-ellipse and Theorem 3 figures");
    const fs::path figures = p.path("figures");
    fs::create_directories(figures);
    const std::vector<std::pair<std::string, std::string>> made = {{"ellipses", "ellipses_arms"}, {"theorem3", "theorem3_ellipses"}};
    std::string error;
    try {
      folder.write("figures/ellipses_arms.json", paper::ellipseFigureJson());
      folder.write("figures/theorem3_ellipses.json", paper::theorem3FigureJson());
    } catch (const std::exception& e) {
      error = e.what();
    }
    const int rc = error.empty() ? p.system("plot_paper_figures", "/usr/bin/python3 " +
                                                                      shellQuoted((dataDirectory() / "studies" / "plots" / "plot_paper_figures.py").string()) +
                                                                      " " + shellQuoted(figures.string()))
                                 : 1;
    for (Claim& c : claims)
      for (const auto& [id, name] : made) {
        if (c.id != id) continue;
        const fs::path png = figures / (name + ".png");
        if (rc == 0 && fs::exists(png))
          c.figures.push_back(p.rel(png));
        else
          c.evidence += error.empty() ? " (its " + name + " figure could not be drawn: logs/plot_paper_figures.log)"
                                      : " (its " + name + " figure has no data: " + error + ")";
      }
  }
  nlohmann::json manifest;
  manifest["job"] = "paper";
  manifest["mode"] = full ? "full" : "default";
  manifest["systems_files"] = systemsFilesJson(claim_options.systems_files);
  manifest["provenance"] = provenance();
  manifest["host"] = [] {
    char buf[256] = {0};
    return gethostname(buf, sizeof buf - 1) == 0 ? std::string(buf) : std::string("unknown");
  }();
  manifest["started_utc"] = started;
  manifest["finished_utc"] = utcStamp();
  manifest["threads"] = a.threads;
  nlohmann::json cj = nlohmann::json::array();
  for (const auto& c : claims) {
    nlohmann::json checks = nlohmann::json::array();
    for (const auto& k : c.checks)
      checks.push_back({{"name", k.name}, {"what", k.what}, {"pass", k.pass()}, {"evaluated", k.evaluated}, {"failed", k.failed},
                        {"skipped", k.skipped}, {"worst_ratio", std::isfinite(k.worst_ratio) ? nlohmann::json(k.worst_ratio) : nlohmann::json("inf")},
                        {"worst_at", k.worst_at}});
    cj.push_back({{"id", c.id}, {"section", c.section}, {"statement", c.statement}, {"pass", c.pass}, {"evidence", c.evidence},
                  {"command", c.command}, {"figures", c.figures}, {"checks", checks}, {"seconds", c.seconds}});
  }
  manifest["claims"] = cj;
  folder.write("claims.json", cj.dump(2) + "\n");
  folder.write("manifest.json", manifest.dump(2) + "\n");
  folder.write("report.md", reportMarkdown(claims, manifest));
  // The 3-D views (docs/viewer.md): the Panda's ellipsoid flattening as the elbow stretches
  // (claim ellipses), a macro/mini and the mini alone (theorem2), the two Pandas' augmented
  // object and its parts (theorem3), and the dual-arm carry run of claim augmented, played.
  ReportViews views;
  bool have_bundle = true;
  try {
    (void)viewerBundle();
  } catch (const IoError& e) {  // not built: the report says so; any other failure is the job's
    have_bundle = false;
    views.missing = e.what();
  }
  if (have_bundle) {
    p.progress("the 3-D views");
    const ShippedRobot panda = findShippedRobot("panda");
    auto robot = std::make_shared<const RobotModel>(RobotModel::fromUrdfFile(panda.urdf_path));
    OperationalPoint tip;
    tip.link = panda.tip;
    tip.p_L = panda.point;
    tip.task = TaskSelection::parse(panda.task);
    RobotScene stretch(robot);
    const int steps = 13;
    const Eigen::VectorXd q0 = panda.nominal_q;
    const double elbow_end = robot->upperLimits()(3) - 0.01;
    for (int k = 0; k < steps; ++k) {
      Eigen::VectorXd q = q0;
      q(3) = q0(3) + (elbow_end - q0(3)) * k / (steps - 1);
      stretch.addConfiguration(q, {tip}, std::nullopt, "q4 = " + fixed(q(3), 3) + " rad");
    }
    std::vector<std::tuple<std::string, std::string, std::string>> made;  // claim, file, scene
    made.emplace_back("ellipses", "views/ellipses_panda.json",
                      stretch.json("Panda: the inertia ellipsoids at the flange as the elbow stretches",
                                   "scrub through 13 configurations from the nominal one to the elbow's limit", "panda_ellipsoids"));
    const ShippedMacroMini mm = findShippedMacroMini("spatial_3r_on_puma");
    made.emplace_back("theorem2", "views/theorem2_spatial_3r_on_puma.json",
                      macroMiniScene(mm.spec, mm.operationalPoint(), mm.miniPoint(), mm.nominal_q, {}, mm.name));
    const ShippedMultiArm ma = findShippedMultiArm("two_panda");
    made.emplace_back("theorem3", "views/theorem3_two_panda.json",
                      multiArmScene(ma.spec, ma.task, ma.R_WO, ma.p_WO, ma.gravity, {}, ma.name));
    const fs::path carry = p.path("scenarios") / "augmented";
    if (fs::exists(carry / "manifest.json"))
      made.emplace_back("augmented", "views/augmented_run.json", runScene(carry, {}, 400));
    // Written once every view is made: the folder holds all of them or none.
    fs::create_directories(p.path("views"));
    for (const auto& [claim, file, scene] : made) {
      folder.write(file, scene + "\n");
      views.by_claim[claim].push_back(scene);
    }
  }
  folder.write("report.html", reportHtml(claims, manifest, folder.staging(), views));
  folder.write("tables.tex", tablesTex(claims, manifest));
  folder.commit();
  const long passed = std::count_if(claims.begin(), claims.end(), [](const Claim& c) { return c.pass; });
  std::cout << "paper: " << passed << " of " << claims.size() << " claims hold; report: " << (folder.final() / "report.md").string() << "\n";
  for (const auto& c : claims) std::cout << "  " << (c.pass ? "PASS " : "FAIL ") << c.id << ": " << c.evidence << "\n";
  return passed == static_cast<long>(claims.size()) ? 0 : 1;
}

}  // namespace

std::function<int()> addPaperCommand(CLI::App& app) {
  auto args = std::make_shared<PaperArgs>();
  CLI::App* sub = app.add_subcommand("paper", "Reproduce the paper's claims on the shipped systems: notebooks-data/paper/<run-id>/report.md");
  addSystemsOption(*sub, args->systems_files);
  sub->add_flag("--full", args->full, "The large sweeps and the full scenario durations");
  CLI::Option* out_root = sub->add_option("--out-root", args->out_root, "Where the paper folder goes (default notebooks-data)");
  CLI::Option* run_id = sub->add_option("--run-id", args->run_id, "The folder's name (default: UTC time)");
  sub->add_option("--out", args->out, "The report folder to create (default <out-root>/paper/<run-id>)")
      ->excludes(out_root)->excludes(run_id);
  sub->add_option("--threads", args->threads, "Study threads (default: all cores)");
  sub->add_flag("--quiet", args->quiet, "No progress on stderr");
  return [sub, args]() { return sub->parsed() ? runPaper(*args) : -1; };
}

}  // namespace opspace::studies::cli
