#include <opspace/studies/study_runner.hpp>

#include <opspace/io/csv_writer.hpp>
#include <opspace/io/progress.hpp>
#include <opspace/io/data_directory.hpp>
#include <opspace/errors.hpp>

#include <unistd.h>

#include <atomic>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include <opspace/studies/detail/run_folder.hpp>
#include <opspace/studies/study_evaluator.hpp>
#include <opspace/studies/usage_error.hpp>

namespace opspace::studies {

namespace fs = std::filesystem;

namespace {

std::string readAll(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

std::string chunkName(long k) {
  std::ostringstream os;
  os << "chunk_" << std::setw(6) << std::setfill('0') << k << ".csv";
  return os.str();
}

std::string hostName() {
  char buf[256] = {0};
  if (gethostname(buf, sizeof buf - 1) != 0) return "unknown";
  return buf;
}

void runPlots(const StudySpec& spec, const fs::path& folder, bool plots, nlohmann::json& manifest) {
  if (spec.plot.empty() || !plots) return;
  const std::string script = (dataDirectory() / "studies" / "plots" / "plot_study.py").string();
  const std::string cmd = "/usr/bin/python3 " + shellQuoted(script) + " " + shellQuoted(folder.string()) + " 1>&2";
  const int rc = std::system(cmd.c_str());
  if (rc != 0) throw std::runtime_error("study: the plot script failed (" + cmd + "); the samples are complete in " + folder.string());
  manifest["plots"] = nlohmann::json::array();
  for (const auto& e : fs::directory_iterator(folder))
    if (e.path().extension() == ".png" || e.path().extension() == ".svg") manifest["plots"].push_back(e.path().filename().string());
  std::sort(manifest["plots"].begin(), manifest["plots"].end());
}

// samples.csv from header.csv and every chunk 0..n-1 (all must exist).
void assembleSamples(const fs::path& folder, const std::vector<fs::path>& chunk_files) {
  std::string all = readAll(folder / "header.csv");
  for (const auto& f : chunk_files) all += readAll(f);
  writeFileAtomically(folder / "samples.csv", all);
}

nlohmann::json baseManifest(const StudySpec& spec, const StudyEvaluator& ev) {
  nlohmann::json m;
  m["study"] = spec.name;
  m["description"] = spec.description;
  m["spec"] = {{"path", spec.path}, {"fnv1a64", textHash(spec.text)}, {"text", spec.text}};
  m["seed"] = spec.seed;
  m["method"] = toString(spec.method);
  m["provenance"] = provenance();
  m["host"] = hostName();
  m["inputs"] = nlohmann::json::parse(ev.describe());
  m["columns"] = ev.columns();
  m["chunk_size"] = spec.chunk;
  return m;
}

}  // namespace

std::pair<int, int> parseShard(const std::string& text) {
  const auto slash = text.find('/');
  int k = 0, n = 0;
  try {
    if (slash == std::string::npos) throw BadInput("no slash");
    size_t used = 0;
    k = std::stoi(text.substr(0, slash), &used);
    if (used != slash) throw BadInput("k");
    n = std::stoi(text.substr(slash + 1), &used);
    if (used != text.size() - slash - 1) throw BadInput("n");
  } catch (const std::exception&) {
    throw UsageError("--shard: expected K/N with integers 1 <= K <= N, got '" + text + "'");
  }
  if (n < 1 || k < 1 || k > n) throw UsageError("--shard: expected K/N with 1 <= K <= N, got '" + text + "'");
  return {k, n};
}

StudyRunResult runStudy(const StudySpec& spec_in, const StudyRunOptions& o) {
  StudySpec spec = spec_in;
  if (o.samples < 0) throw UsageError("--samples must be positive, got " + std::to_string(o.samples));
  const bool overridden = o.samples > 0 && spec.method != SweepMethod::Grid;
  if (overridden) spec.samples = o.samples;
  if (o.threads < 0 || o.threads > 1024) throw UsageError("--threads must be in [0, 1024], got " + std::to_string(o.threads));
  if (o.shards < 1 || o.shard < 1 || o.shard > o.shards) throw UsageError("--shard: expected 1 <= K <= N");
  StudyEvaluator ev(spec, o.route);  // every spec error surfaces here, before anything is written
  const long total = ev.total(), C = spec.chunk;
  const long n_chunks = (total + C - 1) / C;
  std::vector<long> mine;
  for (long k = 0; k < n_chunks; ++k)
    if (k % o.shards == o.shard - 1) mine.push_back(k);
  std::string run_id = o.run_id;
  if (run_id.empty()) {
    run_id = "s" + std::to_string(spec.seed) + "-" + textHash(spec.text + (overridden ? "#samples=" + std::to_string(spec.samples) : "")).substr(0, 8);
    if (o.route == ModelRoute::Simbody) run_id += "-simbody";
    if (o.shards > 1) run_id += "-shard" + std::to_string(o.shard) + "of" + std::to_string(o.shards);
  }
  if (run_id.find('/') != std::string::npos || run_id == "." || run_id == "..")
    throw UsageError("--run-id: a folder name without '/', got '" + run_id + "'");
  StudyRunResult res;
  res.folder = o.out.empty() ? o.out_root / spec.name / run_id : o.out;
  std::string header;
  for (size_t c = 0; c < ev.columns().size(); ++c) header += (c ? "," : "") + ev.columns()[c];
  header += "\n";
  const nlohmann::json shard_info = {{"k", o.shard}, {"n", o.shards}, {"chunks", mine}};
  // The folder's identity: a rerun must be the same study, shard and columns.
  const std::string identity = spec.text + "\n#shard " + std::to_string(o.shard) + "/" + std::to_string(o.shards) +
                               (overridden ? "\n#samples " + std::to_string(spec.samples) : "") +
                               (o.route == ModelRoute::Simbody ? "\n#route simbody" : "");
  if (fs::exists(res.folder)) {
    if (!fs::exists(res.folder / "identity.txt") || readAll(res.folder / "identity.txt") != identity)
      throw UsageError("run folder " + res.folder.string() + " holds a different study or shard; give another --run-id");
    if (fs::exists(res.folder / "manifest.json")) {
      res.already_complete = true;
      for (long k : mine) res.samples += std::min(C, total - k * C);
      if (!o.quiet) std::cerr << "opspace: study " << spec.name << " is already complete in " << res.folder.string() << "\n";
      return res;
    }
  } else {
    fs::create_directories(res.folder / "chunks");
    writeFileAtomically(res.folder / "spec.toml", spec.text);
    writeFileAtomically(res.folder / "header.csv", header);
    writeFileAtomically(res.folder / "identity.txt", identity);
  }
  if (readAll(res.folder / "header.csv") != header)
    throw UsageError("run folder " + res.folder.string() + " has different columns; give another --run-id");
  for (const auto& e : fs::directory_iterator(res.folder / "chunks"))  // leftovers of a killed write
    if (e.path().filename().string().rfind(".", 0) == 0) fs::remove(e.path());
  const std::string started = utcStamp();
  std::vector<long> pending;
  long my_samples = 0;
  for (long k : mine) {
    my_samples += std::min(C, total - k * C);
    if (fs::exists(res.folder / "chunks" / chunkName(k))) ++res.resumed_chunks;
    else pending.push_back(k);
  }
  res.samples = my_samples;
  long pending_samples = 0;
  for (long k : pending) pending_samples += std::min(C, total - k * C);
  const int threads = o.threads > 0 ? o.threads : std::max(1u, std::thread::hardware_concurrency());
  if (!o.quiet && res.resumed_chunks > 0)
    std::cerr << "opspace: resuming " << spec.name << ": " << res.resumed_chunks << " of " << mine.size() << " chunks already done\n";
  std::atomic<size_t> next{0};
  std::atomic<long> done{0};
  std::atomic<bool> failed{false};
  std::mutex error_mutex;
  std::string error;
  auto worker = [&](int tid) {
    try {
      StudyEvaluator local(spec, o.route);
      std::vector<double> row;
      for (size_t idx = next++; idx < pending.size() && !failed; idx = next++) {
        const long k = pending[idx];
        std::string text;
        for (long i = k * C; i < std::min(total, (k + 1) * C); ++i) {
          local.evaluate(i, row);
          for (size_t c = 0; c < row.size(); ++c) {
            if (c) text += ',';
            appendCsvNumber(text, row[c]);  // the one CSV number format (<opspace/io/csv_writer.hpp>)
          }
          text += '\n';
          ++done;
        }
        const fs::path tmp = res.folder / "chunks" / ("." + chunkName(k) + ".tmp" + std::to_string(tid));
        {
          std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
          out << text;
          if (!out.flush()) throw std::runtime_error("cannot write " + tmp.string());
        }
        fs::rename(tmp, res.folder / "chunks" / chunkName(k));
      }
    } catch (const std::exception& e) {
      std::lock_guard<std::mutex> lock(error_mutex);
      if (error.empty()) error = e.what();
      failed = true;
    }
  };
  ProgressDisplay progress("study " + spec.name, "samples", static_cast<double>(pending_samples), o.quiet);
  std::vector<std::thread> pool;
  for (int t = 0; t < std::min<int>(threads, std::max<int>(1, static_cast<int>(pending.size()))); ++t) pool.emplace_back(worker, t);
  std::atomic<bool> finished{false};
  std::thread reporter([&] {
    while (!finished) {
      progress.update(static_cast<double>(done));
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  });
  for (auto& t : pool) t.join();
  finished = true;
  reporter.join();
  progress.finish(static_cast<double>(done));
  if (failed) throw std::runtime_error(error + " (finished chunks are kept in " + res.folder.string() + "; rerun to resume)");
  res.computed = done;
  nlohmann::json m = baseManifest(spec, ev);
  m["started_utc"] = started;
  m["samples_total"] = total;
  m["samples_in_folder"] = my_samples;
  m["computed_this_run"] = res.computed;
  m["resumed_chunks"] = res.resumed_chunks;
  m["chunks"] = static_cast<long>(mine.size());
  m["threads"] = threads;
  m["shard"] = shard_info;
  m["samples_override"] = overridden ? spec.samples : 0;
  if (o.shards == 1) {
    std::vector<fs::path> files;
    for (long k : mine) files.push_back(res.folder / "chunks" / chunkName(k));
    assembleSamples(res.folder, files);
    runPlots(spec, res.folder, o.plots, m);
  }
  m["finished_utc"] = utcStamp();
  writeFileAtomically(res.folder / "manifest.json", m.dump(2) + "\n");
  if (!o.quiet) std::cerr << "opspace: wrote " << res.folder.string() << " (" << my_samples << " samples)\n";
  return res;
}

StudyRunResult mergeStudyShards(const std::vector<fs::path>& shards, const fs::path& out, bool plots, bool quiet) {
  if (shards.empty()) throw UsageError("study merge: give the shard folders");
  std::string spec_text;
  long override_samples = 0;
  int n = 0;
  std::set<int> seen;
  std::map<long, fs::path> chunks;
  for (const auto& dir : shards) {
    if (!fs::exists(dir / "manifest.json"))
      throw UsageError("study merge: " + dir.string() + " is not a finished study run (no manifest.json)");
    const nlohmann::json m = nlohmann::json::parse(readAll(dir / "manifest.json"));
    const std::string text = m["spec"]["text"].get<std::string>();
    const long ov = m.value("samples_override", 0L);
    if (spec_text.empty()) spec_text = text, override_samples = ov;
    else if (text != spec_text || ov != override_samples)
      throw UsageError("study merge: " + dir.string() + " is a shard of a different study or spec");
    const int k = m["shard"]["k"].get<int>(), nn = m["shard"]["n"].get<int>();
    if (n == 0) n = nn;
    else if (nn != n) throw UsageError("study merge: " + dir.string() + " is shard " + std::to_string(k) + "/" + std::to_string(nn) +
                                       ", the others are of " + std::to_string(n));
    if (!seen.insert(k).second) throw UsageError("study merge: shard " + std::to_string(k) + "/" + std::to_string(n) + " is given twice");
    for (long c : m["shard"]["chunks"].get<std::vector<long>>()) {
      const fs::path f = dir / "chunks" / chunkName(c);
      if (!fs::exists(f)) throw UsageError("study merge: " + f.string() + " is missing");
      chunks[c] = f;
    }
  }
  for (int k = 1; k <= n; ++k)
    if (!seen.count(k)) throw UsageError("study merge: shard " + std::to_string(k) + "/" + std::to_string(n) + " is missing");
  if (fs::exists(out)) throw UsageError("study merge: " + out.string() + " exists already");
  const fs::path spec_file = shards.front() / "spec.toml";
  StudySpec spec = parseStudySpec(spec_file.string());
  if (override_samples > 0) spec.samples = override_samples;
  StudyEvaluator ev(spec);
  const long total = ev.total(), n_chunks = (total + spec.chunk - 1) / spec.chunk;
  if (static_cast<long>(chunks.size()) != n_chunks)
    throw UsageError("study merge: the shards hold " + std::to_string(chunks.size()) + " chunks; the study has " + std::to_string(n_chunks));
  const fs::path staging = out.string() + ".partial";
  fs::remove_all(staging);
  fs::create_directories(staging / "chunks");
  StudyRunResult res;
  try {
    std::vector<fs::path> files;
    for (const auto& [c, f] : chunks) {
      fs::copy_file(f, staging / "chunks" / chunkName(c));
      files.push_back(staging / "chunks" / chunkName(c));
    }
    fs::copy_file(shards.front() / "header.csv", staging / "header.csv");
    writeFileAtomically(staging / "spec.toml", spec_text);
    writeFileAtomically(staging / "identity.txt", spec_text + "\n#shard 1/1" +
                                                      (override_samples > 0 ? "\n#samples " + std::to_string(override_samples) : ""));
    assembleSamples(staging, files);
    nlohmann::json m = baseManifest(spec, ev);
    m["spec"]["path"] = spec_file.string();
    m["samples_total"] = total;
    m["samples_in_folder"] = total;
    m["chunks"] = n_chunks;
    m["shard"] = {{"k", 1}, {"n", 1}, {"merged_from", n}};
    m["samples_override"] = override_samples;
    nlohmann::json from = nlohmann::json::array();
    for (const auto& d : shards) from.push_back(d.string());
    m["merged_shards"] = from;
    runPlots(spec, staging, plots, m);
    m["finished_utc"] = utcStamp();
    writeFileAtomically(staging / "manifest.json", m.dump(2) + "\n");
    fs::create_directories(out.parent_path().empty() ? fs::path(".") : out.parent_path());
    fs::rename(staging, out);
  } catch (...) {
    fs::remove_all(staging);
    throw;
  }
  res.folder = out;
  res.samples = total;
  if (!quiet) std::cerr << "opspace: merged " << n << " shards into " << out.string() << " (" << total << " samples)\n";
  return res;
}

}  // namespace opspace::studies
