#include <opspace/studies/study_runner.hpp>

#include <opspace/io/csv_writer.hpp>
#include <opspace/io/progress.hpp>
#include <opspace/io/data_directory.hpp>
#include <opspace/errors.hpp>

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <optional>

#include <atomic>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <iomanip>
#include <iostream>
#include <condition_variable>
#include <deque>
#include <exception>
#include <mutex>
#include <map>
#include <set>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>
#include <zlib.h>

#include <opspace/studies/detail/run_folder.hpp>
#include <opspace/studies/detail/work_bounds.hpp>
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

// A chunk file is one line "# opspace-chunk rows=<n> crc32=<zlib CRC-32 of the rows, hex>" and
// then its rows: a chunk that a power loss truncated or emptied is seen as damaged, never trusted.
constexpr const char* kChunkTag = "# opspace-chunk rows=";

std::string crc32Hex(const char* data, size_t size) {
  uLong crc = ::crc32(0L, Z_NULL, 0);
  while (size > 0) {  // zlib takes uInt lengths
    const uInt n = static_cast<uInt>(std::min<size_t>(size, 1u << 30));
    crc = ::crc32(crc, reinterpret_cast<const Bytef*>(data), n);
    data += n;
    size -= n;
  }
  char buf[16];
  std::snprintf(buf, sizeof buf, "%08lx", static_cast<unsigned long>(crc));
  return buf;
}

std::string chunkFile(const std::string& rows_text, long rows) {
  return std::string(kChunkTag) + std::to_string(rows) + " crc32=" + crc32Hex(rows_text.data(), rows_text.size()) + "\n" + rows_text;
}

// Where the rows of chunk file `text` start when it is whole and holds `rows` rows; else
// nothing, with why.
std::optional<size_t> chunkRowsStart(const std::string& text, long rows, std::string* why = nullptr) {
  const size_t eol = text.find('\n');
  const std::string expected_tag = std::string(kChunkTag) + std::to_string(rows) + " crc32=";
  auto bad = [&](const std::string& reason) -> std::optional<size_t> {
    if (why) *why = reason;
    return std::nullopt;
  };
  if (eol == std::string::npos || text.compare(0, expected_tag.size(), expected_tag) != 0)
    return bad(text.empty() ? "empty" : "no checksum line for " + std::to_string(rows) + " rows");
  const char* body = text.data() + eol + 1;
  const size_t size = text.size() - eol - 1;
  if (text.compare(expected_tag.size(), eol - expected_tag.size(), crc32Hex(body, size)) != 0) return bad("checksum mismatch");
  if (static_cast<long>(std::count(body, body + size, '\n')) != rows) return bad("wrong row count");
  return eol + 1;
}

bool chunkIsWhole(const fs::path& f, long rows, std::string* why) { return chunkRowsStart(readAll(f), rows, why).has_value(); }

// samples.csv from header.csv and every chunk (each checked whole): chunk_files[i] is chunk
// `indices[i]` of a study of `total` samples in chunks of `C`.
void assembleSamples(const fs::path& folder, const std::vector<fs::path>& chunk_files, const std::vector<long>& indices,
                     long total, long C) {
  std::string all = readAll(folder / "header.csv");
  for (size_t i = 0; i < chunk_files.size(); ++i) {
    std::string why;
    const std::string text = readAll(chunk_files[i]);
    const auto start = chunkRowsStart(text, std::min(C, total - indices[i] * C), &why);
    if (!start) throw IoError(chunk_files[i].string() + ": the chunk is damaged (" + why + "); rerun the study (or that shard) to recompute it");
    all.append(text, *start, std::string::npos);
  }
  writeFileAtomically(folder / "samples.csv", all);
}

// An advisory lock on a study folder (flock on <folder>/.lock), released by the kernel when the
// process ends however it ends.
class FolderLock {
 public:
  explicit FolderLock(const fs::path& folder) : path_(folder / ".lock") {
    fd_ = ::open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) throw IoError("cannot open " + path_.string() + " (" + std::strerror(errno) + ")");
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      const int err = errno;
      ::close(fd_);
      if (err == EWOULDBLOCK)
        throw IoError("study folder " + folder.string() + " is busy: another run is writing it (wait for it, or give another --run-id)");
      throw IoError("cannot lock " + path_.string() + " (" + std::strerror(err) + ")");
    }
  }
  ~FolderLock() { ::close(fd_); }
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;

 private:
  fs::path path_;
  int fd_ = -1;
};

nlohmann::json baseManifest(const StudySpec& spec, const StudyEvaluator& ev) {
  nlohmann::json m;
  m["study"] = spec.name;
  m["description"] = spec.description;
  m["spec"] = {{"path", spec.path}, {"fnv1a64", textHash(spec.text)}, {"text", spec.text}, {"base_dir", spec.base_dir},
               {"systems_files", spec.systems_files}};
  m["seed"] = spec.seed;
  m["method"] = toString(spec.method);
  m["provenance"] = provenance();
  m["host"] = hostName();
  m["inputs"] = nlohmann::json::parse(ev.describe());
  m["warnings"] = ev.warnings();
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

void checkStudyBounds(const std::string& where, const StudyEvaluator& ev, const StudyRunOptions& o) {
  using detail::boundFigure;
  detail::checkWorkBound("--max-samples", o.max_samples);
  detail::checkWorkBound("--max-output-bytes", o.max_output_bytes);
  const double configurations = static_cast<double>(ev.configurationsPerPoint());
  const double points = ev.parameterPoints();
  const double samples = configurations * points;
  if (samples > o.max_samples)
    throw UsageError(where + ": the study has " + boundFigure(samples) + " samples (" + boundFigure(configurations) + " configurations x " +
                     boundFigure(points) + " parameter points), more than --max-samples = " + boundFigure(o.max_samples) +
                     "; give --max-samples (Python: max_samples=) to run it anyway, or sweep less");
  const double bytes = samples * static_cast<double>(ev.columns().size()) * 24.0;
  if (o.shards == 1 && bytes > o.max_output_bytes)  // a shard never assembles samples.csv (study merge does)
    throw UsageError(where + ": samples.csv would be about " + boundFigure(bytes) + " bytes (" + boundFigure(samples) + " samples x " +
                     std::to_string(ev.columns().size()) + " columns x 24 bytes), more than "
                     "--max-output-bytes = " + boundFigure(o.max_output_bytes) + "; give --max-output-bytes (Python: max_output_bytes=) to run it anyway, or "
                     "run it as shards (--shard K/N), whose folders keep their chunks without assembling samples.csv");
}

// samples.csv written as a stream, in chunk order, under a temporary name until finish() has
// written every chunk and synced it; removed if the run ends without finish(). offer() is called
// by one thread only (the committer).
class SamplesStream {
 public:
  SamplesStream(const fs::path& folder, const std::string& header, const std::vector<long>& order,
                const std::vector<long>& computed_now, long total, long C, bool active)
      : active_(active), folder_(folder), order_(order), computed_now_(computed_now.begin(), computed_now.end()), total_(total), C_(C) {
    if (!active_) return;
    tmp_ = folder / (".samples.csv." + std::to_string(::getpid()) + ".tmp");
    out_.open(tmp_, std::ios::binary | std::ios::trunc);
    if (!out_) throw IoError("cannot create " + tmp_.string() + " (" + std::strerror(errno) + ")");
    out_.write(header.data(), static_cast<std::streamsize>(header.size()));
    drain();  // resumed chunks at the front go out at once
  }
  ~SamplesStream() {
    if (!active_ || done_) return;
    if (out_.is_open()) out_.close();
    std::error_code ec;
    fs::remove(tmp_, ec);
  }
  SamplesStream(const SamplesStream&) = delete;
  SamplesStream& operator=(const SamplesStream&) = delete;

  void offer(long chunk, std::string rows) {
    if (!active_) return;
    // Held in memory while an earlier chunk is still being computed, up to kMaxHeld chunks;
    // beyond that the rows are dropped and read back from the chunk's file (already renamed
    // and synced) when their turn comes, so a slow chunk never makes the whole study wait in
    // memory.
    if (held_.size() < kMaxHeld) held_.emplace(chunk, std::move(rows));
    else on_disk_.insert(chunk);
    drain();
  }
  void finish() {
    if (!active_) return;
    drain();
    if (next_ != order_.size()) throw std::logic_error("study: samples.csv is missing chunk " + std::to_string(order_[next_]));
    closeChecked(out_, tmp_);
    std::error_code ec;
    fs::rename(tmp_, folder_ / "samples.csv", ec);
    if (ec) throw IoError("cannot rename " + tmp_.string() + " to " + (folder_ / "samples.csv").string() + ": " + ec.message());
    done_ = true;
  }

 private:
  void drain() {
    while (next_ < order_.size()) {
      const long k = order_[next_];
      const auto it = held_.find(k);
      if (it != held_.end()) {
        out_.write(it->second.data(), static_cast<std::streamsize>(it->second.size()));
        held_.erase(it);
      } else if (!computed_now_.count(k) || on_disk_.count(k)) {  // resumed, or not held: from its file
        const fs::path f = folder_ / "chunks" / chunkName(k);
        std::string why;
        const std::string text = readAll(f);
        const auto start = chunkRowsStart(text, std::min(C_, total_ - k * C_), &why);
        if (!start) throw IoError(f.string() + ": the chunk is damaged (" + why + "); rerun the study to recompute it");
        out_.write(text.data() + *start, static_cast<std::streamsize>(text.size() - *start));
      } else {
        return;  // computed now, not done yet
      }
      if (!out_) throw IoError("cannot write " + tmp_.string() + " (" + std::strerror(errno) + "): the disk may be full");
      ++next_;
    }
  }

  bool active_ = false, done_ = false;
  fs::path folder_, tmp_;
  std::ofstream out_;
  std::vector<long> order_;
  std::set<long> computed_now_;
  static constexpr size_t kMaxHeld = 64;
  std::map<long, std::string> held_;
  std::set<long> on_disk_;
  size_t next_ = 0;
  long total_ = 0, C_ = 1;
};

StudyRunResult runStudy(const StudySpec& spec_in, const StudyRunOptions& o) {
  StudySpec spec = spec_in;
  if (o.samples < 0) throw UsageError("--samples must be positive, got " + std::to_string(o.samples));
  const bool overridden = o.samples > 0 && spec.method != SweepMethod::Grid;
  if (overridden) spec.samples = o.samples;
  if (o.threads < 0 || o.threads > 1024) throw UsageError("--threads must be in [0, 1024], got " + std::to_string(o.threads));
  if (o.shards < 1 || o.shard < 1 || o.shard > o.shards) throw UsageError("--shard: expected 1 <= K <= N");
  StudyEvaluator ev(spec, o.route);  // every spec error surfaces here, before anything is written
  checkStudyBounds(spec.path.empty() ? "study " + spec.name : spec.path, ev, o);
  if (o.warnings)
    for (const auto& w : ev.warnings()) std::cerr << "opspace: warning: " << w << "\n";
  const long total = ev.total(), C = spec.chunk;
  const long n_chunks = (total + C - 1) / C;
  std::vector<long> mine;
  for (long k = 0; k < n_chunks; ++k)
    if (k % o.shards == o.shard - 1) mine.push_back(k);
  // The user registries the spec's names were found in are part of what the study is: their
  // contents go into the folder's identity and the default run id (nothing when there are none).
  const std::string systems = systemsIdentity(spec);
  std::string run_id = o.run_id;
  if (run_id.empty()) {
    run_id = "s" + std::to_string(spec.seed) + "-" +
             textHash(spec.text + systems + (overridden ? "#samples=" + std::to_string(spec.samples) : "")).substr(0, 8);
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
  const std::string identity = spec.text + systems + "\n#shard " + std::to_string(o.shard) + "/" + std::to_string(o.shards) +
                               (overridden ? "\n#samples " + std::to_string(spec.samples) : "") +
                               (o.route == ModelRoute::Simbody ? "\n#route simbody" : "");
  // A folder without its identity is taken over only if it holds nothing else that a run writes
  // (a run killed right after creating it); anything else is not ours to overwrite.
  const bool existed = fs::exists(res.folder);
  if (existed && !fs::is_directory(res.folder))
    throw UsageError("run folder " + res.folder.string() + " exists and is not a folder; give another --run-id or --out");
  if (existed && !fs::exists(res.folder / "identity.txt"))
    for (const auto& e : fs::directory_iterator(res.folder)) {
      const std::string f = e.path().filename().string();
      const bool ours = f == ".lock" || f == "spec.toml" || f == "header.csv" || (f.rfind(".", 0) == 0 && f.size() > 4 && f.substr(f.size() - 4) == ".tmp") ||
                        (f == "chunks" && fs::is_directory(e.path()) && fs::is_empty(e.path()));
      if (!ours) throw UsageError("run folder " + res.folder.string() + " holds files of something else ('" + f + "'); give another --run-id");
    }
  fs::create_directories(res.folder / "chunks");
  const FolderLock folder_lock(res.folder);  // held until this function returns
  if (!fs::exists(res.folder / "identity.txt")) {
    writeFileAtomically(res.folder / "spec.toml", spec.text);
    writeFileAtomically(res.folder / "header.csv", header);
    writeFileAtomically(res.folder / "identity.txt", identity);
  } else {
    if (readAll(res.folder / "identity.txt") != identity)
      throw UsageError("run folder " + res.folder.string() + " holds a different study or shard; give another --run-id");
    if (fs::exists(res.folder / "manifest.json")) {
      // A shard's chunks are its result (study merge reads them): a finished shard with a damaged
      // chunk is reopened, so that a rerun repairs what merge refuses.
      bool whole = true;
      if (o.shards > 1)
        for (long k : mine) {
          std::string why;
          const fs::path f = res.folder / "chunks" / chunkName(k);
          if (!fs::exists(f) || !chunkIsWhole(f, std::min(C, total - k * C), &why)) whole = false;
        }
      if (whole) {
        res.already_complete = true;
        for (long k : mine) res.samples += std::min(C, total - k * C);
        if (!o.quiet) std::cerr << "opspace: study " << spec.name << " is already complete in " << res.folder.string() << "\n";
        return res;
      }
      if (!o.quiet) std::cerr << "opspace: shard " << res.folder.string() << " has a damaged chunk: reopening it\n";
      fs::remove(res.folder / "manifest.json");
    }
  }
  if (readAll(res.folder / "header.csv") != header)
    throw UsageError("run folder " + res.folder.string() + " has different columns; give another --run-id");
  for (const auto& e : fs::directory_iterator(res.folder / "chunks"))  // leftovers of a killed write
    if (e.path().filename().string().rfind(".", 0) == 0) fs::remove(e.path());
  for (const auto& e : fs::directory_iterator(res.folder)) {  // a killed run's partial samples.csv
    const std::string f = e.path().filename().string();
    if (f.rfind(".samples.csv.", 0) == 0 && f.size() > 4 && f.substr(f.size() - 4) == ".tmp") fs::remove(e.path());
  }
  const std::string started = utcStamp();
  std::vector<long> pending;
  long my_samples = 0;
  for (long k : mine) {
    const long rows = std::min(C, total - k * C);
    my_samples += rows;
    const fs::path f = res.folder / "chunks" / chunkName(k);
    if (fs::exists(f)) {
      std::string why;
      if (chunkIsWhole(f, rows, &why)) {
        ++res.resumed_chunks;
        continue;
      }
      if (!o.quiet) std::cerr << "opspace: " << f.string() << " is damaged (" << why << "): recomputing it\n";
      fs::remove(f);
      ++res.damaged_chunks;
    }
    pending.push_back(k);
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
  // fsync takes milliseconds of waiting per chunk: one thread does it (and the rename) while the
  // workers go on computing, so a chunk becomes visible only once its bytes are on disk.
  struct CommitJob {
    fs::path tmp, final;
    long chunk = 0;
    std::string rows;  // the chunk's rows, for samples.csv
  };
  struct Committer {
    std::mutex m;
    std::condition_variable cv;
    std::deque<CommitJob> queue;
    bool closing = false;
    void push(CommitJob job) {
      {
        std::lock_guard<std::mutex> g(m);
        queue.push_back(std::move(job));
      }
      cv.notify_one();
    }
  } committer;
  // samples.csv is streamed (#21) by the committer: each chunk's rows go out in chunk order as
  // soon as every chunk before it is done, from memory for a chunk computed now and from its
  // file (checked whole) for a resumed one. Nothing is read back, and samples.csv never has to
  // fit in memory. A shard has no samples.csv (study merge assembles the shards').
  SamplesStream samples(res.folder, header, mine, pending, total, C, o.shards == 1);
  auto commit_loop = [&] {
    for (;;) {
      CommitJob job;
      {
        std::unique_lock<std::mutex> g(committer.m);
        committer.cv.wait(g, [&] { return committer.closing || !committer.queue.empty(); });
        if (committer.queue.empty()) return;
        job = std::move(committer.queue.front());
        committer.queue.pop_front();
      }
      try {
        syncPath(job.tmp);
        std::error_code ec;
        fs::rename(job.tmp, job.final, ec);
        if (ec) throw IoError("cannot rename " + job.tmp.string() + " to " + job.final.string() + ": " + ec.message());
        if (!failed) samples.offer(job.chunk, std::move(job.rows));
      } catch (const std::exception& e) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (error.empty()) error = e.what();
        failed = true;
      }
    }
  };
  // Every thread started here is joined on every way out: if starting one throws (no threads
  // left, say), the others are told to stop and joined before the exception leaves.
  ProgressDisplay progress("study " + spec.name, "samples", static_cast<double>(pending_samples), o.quiet);
  std::vector<std::thread> pool;
  std::thread committer_thread, reporter;
  std::atomic<bool> finished{false};
  std::mutex finish_mutex;
  std::condition_variable finish_cv;
  bool stopped = false;
  auto stop_all = [&] {
    if (stopped) return;
    stopped = true;
    for (auto& t : pool)
      if (t.joinable()) t.join();
    {
      std::lock_guard<std::mutex> g(committer.m);
      committer.closing = true;
    }
    committer.cv.notify_one();
    if (committer_thread.joinable()) committer_thread.join();
    {
      std::lock_guard<std::mutex> g(finish_mutex);
      finished = true;
    }
    finish_cv.notify_all();
    if (reporter.joinable()) reporter.join();
  };
  struct ThreadGuard {
    std::function<void()> stop;
    std::atomic<bool>& failed;
    ~ThreadGuard() {
      if (std::uncaught_exceptions() > 0) failed = true;  // the workers stop at their next chunk
      stop();
    }
  } guard{stop_all, failed};
  committer_thread = std::thread(commit_loop);
  auto worker = [&](int) {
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
        // Written whole and checksummed under a temporary name; the committer fsyncs and renames it.
        const fs::path tmp = res.folder / "chunks" / ("." + chunkName(k) + ".tmp");
        {
          std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
          if (!out) throw IoError("cannot create " + tmp.string() + " (" + std::strerror(errno) + ")");
          out << chunkFile(text, std::min(C, total - k * C));
          closeChecked(out, tmp, /*sync=*/false);
        }
        committer.push({tmp, res.folder / "chunks" / chunkName(k), k, std::move(text)});
      }
    } catch (const std::exception& e) {
      std::lock_guard<std::mutex> lock(error_mutex);
      if (error.empty()) error = e.what();
      failed = true;
    }
  };
  for (int t = 0; t < std::min<int>(threads, std::max<int>(1, static_cast<int>(pending.size()))); ++t) pool.emplace_back(worker, t);
  reporter = std::thread([&] {
    // Wakes every 100 ms to redraw, and at once when the run finishes (a sleep here used to add
    // up to 100 ms to every run).
    std::unique_lock<std::mutex> g(finish_mutex);
    while (!finished) {
      progress.update(static_cast<double>(done));
      finish_cv.wait_for(g, std::chrono::milliseconds(100), [&] { return finished.load(); });
    }
  });
  stop_all();
  progress.finish(static_cast<double>(done));
  if (failed) throw std::runtime_error(error + " (finished chunks are kept in " + res.folder.string() + "; rerun to resume)");
  res.computed = done;
  nlohmann::json m = baseManifest(spec, ev);
  m["started_utc"] = started;
  m["samples_total"] = total;
  m["samples_in_folder"] = my_samples;
  m["computed_this_run"] = res.computed;
  m["resumed_chunks"] = res.resumed_chunks;
  m["damaged_chunks_recomputed"] = res.damaged_chunks;
  m["chunks"] = static_cast<long>(mine.size());
  m["threads"] = threads;
  m["shard"] = shard_info;
  m["samples_override"] = overridden ? spec.samples : 0;
  if (o.shards == 1) {
    samples.finish();
    runPlots(spec, res.folder, o.plots, m);
  }
  m["finished_utc"] = utcStamp();
  syncPath(res.folder / "chunks");  // every chunk's rename is on disk before the manifest says done
  writeFileAtomically(res.folder / "manifest.json", m.dump(2) + "\n");
  if (!o.quiet) std::cerr << "opspace: wrote " << res.folder.string() << " (" << my_samples << " samples)\n";
  return res;
}

std::string systemsIdentity(const StudySpec& spec) {
  std::string systems;
  for (const auto& f : spec.systems_files) systems += "\n#systems " + f + " " + fileHash(f);
  return systems;
}

StudyRunResult mergeStudyShards(const std::vector<fs::path>& shards, const fs::path& out, bool plots, bool quiet) {
  if (shards.empty()) throw UsageError("study merge: give the shard folders");
  std::string spec_text;
  nlohmann::json shard_systems;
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
    const nlohmann::json systems = m["inputs"].value("systems_files", nlohmann::json::array());
    if (spec_text.empty()) spec_text = text, override_samples = ov, shard_systems = systems;
    else if (text != spec_text || ov != override_samples)
      throw UsageError("study merge: " + dir.string() + " is a shard of a different study or spec");
    else if (systems != shard_systems)
      throw UsageError("study merge: " + dir.string() + " was computed with other systems files (or other contents of them) "
                       "than " + shards.front().string());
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
  // The copy of the spec, read with the original spec's folder and user registries (its relative
  // paths and system names mean what they meant when the shards ran).
  const nlohmann::json first = nlohmann::json::parse(readAll(shards.front() / "manifest.json"));
  const nlohmann::json& sm = first["spec"];
  const std::vector<std::string> systems_files =
      sm.contains("systems_files") ? sm["systems_files"].get<std::vector<std::string>>() : std::vector<std::string>{};
  StudySpec spec = parseStudySpec(spec_file.string(), SystemRegistry::withFiles(systems_files),
                                  sm.contains("base_dir") ? sm["base_dir"].get<std::string>() : std::string());
  for (const auto& f : shard_systems)  // the registries as the shards read them, unchanged since
    if (fileHash(f["file"].get<std::string>()) != f["fnv1a64"].get<std::string>())
      throw UsageError("study merge: " + f["file"].get<std::string>() + " has changed since the shards ran; rerun them");
  if (override_samples > 0) spec.samples = override_samples;
  StudyEvaluator ev(spec);
  const long total = ev.total(), n_chunks = (total + spec.chunk - 1) / spec.chunk;
  if (static_cast<long>(chunks.size()) != n_chunks)
    throw UsageError("study merge: the shards hold " + std::to_string(chunks.size()) + " chunks; the study has " + std::to_string(n_chunks));
  for (const auto& [c, f] : chunks) {  // every shard's chunks checked where they are, before anything is written
    std::string why;
    if (!chunkIsWhole(f, std::min(spec.chunk, total - c * spec.chunk), &why))
      throw IoError(f.string() + ": the chunk is damaged (" + why + "); rerun that shard (it reopens itself) to recompute it");
  }
  RunFolder folder(out);  // staged in a folder of this merge alone, renamed on commit
  const fs::path staging = folder.staging();
  fs::create_directories(staging / "chunks");
  StudyRunResult res;
  {
    std::vector<fs::path> files;
    std::vector<long> indices;
    for (const auto& [c, f] : chunks) {
      fs::copy_file(f, staging / "chunks" / chunkName(c));
      files.push_back(staging / "chunks" / chunkName(c));
      indices.push_back(c);
    }
    fs::copy_file(shards.front() / "header.csv", staging / "header.csv");
    writeFileAtomically(staging / "spec.toml", spec_text);
    writeFileAtomically(staging / "identity.txt", spec_text + systemsIdentity(spec) + "\n#shard 1/1" +
                                                      (override_samples > 0 ? "\n#samples " + std::to_string(override_samples) : ""));
    assembleSamples(staging, files, indices, total, spec.chunk);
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
    folder.write("manifest.json", m.dump(2) + "\n");
    folder.commit();  // fsyncs every file (the copied chunks too) and renames
  }
  res.folder = out;
  res.samples = total;
  if (!quiet) std::cerr << "opspace: merged " << n << " shards into " << out.string() << " (" << total << " samples)\n";
  return res;
}

}  // namespace opspace::studies
