// opspace-mpi: a study spread over MPI ranks (issue #9; Debian OpenMPI, optional component).
//   mpirun -np N opspace-mpi SPEC [--systems FILE.toml] [--out-root DIR] [--run-id ID] [--threads T] [--samples S] [--no-plots]
// Rank r computes shard r+1 of N (studies/engine: the same chunks `opspace study run --shard`
// computes) into a private folder, sends its files to rank 0 over MPI (so no shared file
// system is needed), and rank 0 merges them into <out-root>/<study>/<run-id>/, byte-identical
// to a one-process run. Exit 0 on success, 1 when a rank fails, 2 for bad input (on every rank).

#include <mpi.h>
#include <unistd.h>

#include <CLI/CLI.hpp>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <vector>

#include <opspace/studies/detail/run_folder.hpp>
#include <opspace/studies/study_runner.hpp>
#include <opspace/studies/study_spec.hpp>
#include <opspace/studies/usage_error.hpp>

namespace fs = std::filesystem;
using namespace opspace::studies;

namespace {

std::string readAll(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

// A folder's files as one buffer: per file, its relative name and bytes, each with its size.
std::string pack(const fs::path& dir) {
  std::string out;
  auto put = [&out](const std::string& s) {
    const std::uint64_t n = s.size();
    out.append(reinterpret_cast<const char*>(&n), sizeof n);
    out += s;
  };
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) {
      put(fs::relative(e.path(), dir).string());
      put(readAll(e.path()));
    }
  return out;
}

void unpack(const std::string& buf, const fs::path& dir) {
  size_t at = 0;
  auto get = [&]() {
    std::uint64_t n = 0;
    if (at + sizeof n > buf.size()) throw std::runtime_error("opspace-mpi: truncated shard message");
    std::copy(buf.data() + at, buf.data() + at + sizeof n, reinterpret_cast<char*>(&n));
    at += sizeof n;
    if (at + n > buf.size()) throw std::runtime_error("opspace-mpi: truncated shard message");
    std::string s = buf.substr(at, n);
    at += n;
    return s;
  };
  while (at < buf.size()) {
    const fs::path name = get();
    const std::string bytes = get();
    fs::create_directories((dir / name).parent_path());
    std::ofstream(dir / name, std::ios::binary) << bytes;
  }
}

}  // namespace

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  int rank = 0, size = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  CLI::App app{"opspace-mpi: one study over MPI ranks (shard per rank, merged on rank 0)"};
  std::string spec_arg, out_root = "notebooks-data", run_id;
  std::vector<std::string> systems_files;
  int threads = 0;
  long samples = 0;
  bool no_plots = false;
  app.add_option("spec", spec_arg, "A built-in study's name or a spec file")->required();
  app.add_option("--systems", systems_files, "A registry of your own robots and systems (docs/systems.md); repeatable")
      ->expected(1)
      ->allow_extra_args(false)  // one file per --systems: a positional after it is not a second file
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  app.add_option("--out-root", out_root, "Where the study folders go (default notebooks-data)");
  app.add_option("--run-id", run_id, "The merged run folder's name (default: s<seed>-<spec hash>-mpi<N>)");
  app.add_option("--threads", threads, "Threads per rank (default: all cores)");
  app.add_option("--samples", samples, "Override the spec's [sweep] samples");
  app.add_flag("--no-plots", no_plots, "Skip the plot script");
  int code = 0;
  std::string message;
  StudySpec spec;
  try {
    app.parse(argc, argv);
    spec = parseStudySpec(resolveStudySpec(spec_arg), opspace::SystemRegistry::withFiles(systems_files));
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) {
      if (rank == 0) app.exit(e);
      MPI_Finalize();
      return 0;
    }
    code = 2, message = e.what();
  } catch (const opspace::BadInput& e) {
    code = 2, message = e.what();
  }
  // Each rank: its shard into a private folder.
  const fs::path scratch = fs::temp_directory_path() / ("opspace_mpi_" + std::to_string(::getpid()) + "_r" + std::to_string(rank));
  fs::path shard_dir;
  if (code == 0) {
    try {
      StudyRunOptions o;
      o.out_root = scratch;
      o.run_id = "shard";
      o.threads = threads;
      o.shard = rank + 1;
      o.shards = size;
      o.quiet = rank != 0;
      o.warnings = rank == 0;
      o.plots = false;
      o.samples = samples;
      shard_dir = runStudy(spec, o).folder;
    } catch (const opspace::BadInput& e) {
      code = 2, message = e.what();
    } catch (const std::exception& e) {
      code = 1, message = e.what();
    }
  }
  int worst = 0;
  MPI_Allreduce(&code, &worst, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
  if (worst != 0) {
    if (code != 0) std::cerr << "opspace-mpi: rank " << rank << ": error: " << message << "\n";
    fs::remove_all(scratch);
    MPI_Finalize();
    return worst;
  }
  // Gather the shards on rank 0 and merge.
  if (rank != 0) {
    const std::string buf = pack(shard_dir);
    const unsigned long long n = buf.size();
    MPI_Send(&n, 1, MPI_UNSIGNED_LONG_LONG, 0, 1, MPI_COMM_WORLD);
    for (unsigned long long off = 0; off < n; off += (1u << 30))  // MPI counts are ints: 1 GiB pieces
      MPI_Send(buf.data() + off, static_cast<int>(std::min<unsigned long long>(n - off, 1u << 30)), MPI_CHAR, 0, 2, MPI_COMM_WORLD);
  }
  int merged = 0;
  if (rank == 0) {
    try {
      std::vector<fs::path> shards{shard_dir};
      for (int r = 1; r < size; ++r) {
        unsigned long long n = 0;
        MPI_Recv(&n, 1, MPI_UNSIGNED_LONG_LONG, r, 1, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
        std::string buf(n, '\0');
        for (unsigned long long off = 0; off < n; off += (1u << 30))
          MPI_Recv(buf.data() + off, static_cast<int>(std::min<unsigned long long>(n - off, 1u << 30)), MPI_CHAR, r, 2, MPI_COMM_WORLD,
                   MPI_STATUS_IGNORE);
        const fs::path dir = scratch / ("from_rank" + std::to_string(r));
        unpack(buf, dir);
        shards.push_back(dir);
      }
      const std::string id = run_id.empty() ? "s" + std::to_string(spec.seed) + "-" +
                                                  textHash(spec.text + systemsIdentity(spec) + (samples > 0 ? "#samples=" + std::to_string(samples) : "")).substr(0, 8) +
                                                  "-mpi" + std::to_string(size)
                                            : run_id;
      const auto res = mergeStudyShards(shards, fs::path(out_root) / spec.name / id, !no_plots, false);
      std::cout << res.folder.string() << "\n";
    } catch (const opspace::BadInput& e) {
      std::cerr << "opspace-mpi: error: " << e.what() << "\n";
      merged = 2;
    } catch (const std::exception& e) {
      std::cerr << "opspace-mpi: error: " << e.what() << "\n";
      merged = 1;
    }
  }
  MPI_Bcast(&merged, 1, MPI_INT, 0, MPI_COMM_WORLD);
  fs::remove_all(scratch);
  MPI_Finalize();
  return merged;
}
