#pragma once
// Running a study (issue #9) into notebooks-data/<study>/<run-id>/:
//   spec.toml, header.csv          written first (the run's identity; a rerun must match)
//   chunks/chunk_<k>.csv           checkpoints: chunk k holds samples [k C, (k + 1) C), each file
//                                  written whole (temporary name, then rename)
//   samples.csv                    on completion: the header and every chunk in order
//   manifest.json                  on completion: spec, seed, version and git commit, library
//                                  versions, host, start and end times, sample counts, inputs
//   *.png, *.svg                   the spec's plot (studies/plots/plot_study.py)
// Chunks are spread over threads; every sample is a pure function of its index, so the bytes
// do not depend on the thread count. A killed run is resumed by the same command: finished
// chunks are kept, the rest computed. `--shard K/N` computes the chunks k with k mod N = K - 1
// into its own folder; mergeStudyShards() joins the shards into the same bytes as one run.

#include <filesystem>
#include <string>
#include <vector>

#include <opspace/studies/study_evaluator.hpp>
#include <opspace/studies/study_spec.hpp>

namespace opspace::studies {

struct StudyRunOptions {
  /// The run folder itself (--out); empty: out_root/<study>/<run_id>.
  std::filesystem::path out;
  std::filesystem::path out_root = "notebooks-data";
  std::string run_id;          ///< default: s<seed>-<spec hash>, plus -shard<K>of<N>
  int threads = 0;             ///< 0: all cores
  int shard = 1, shards = 1;   ///< 1-based
  bool quiet = false;            ///< no progress on stderr (the model's warnings still print)
  bool warnings = true;          ///< print the model's and the sweep's warnings on stderr (opspace-mpi: rank 0 only)
  bool plots = true;
  long samples = 0;            ///< overrides [sweep] samples (random, halton); 0: the spec's
  /// Work bounds, checked before anything is written (docs/reliability.md "Bounds"): the
  /// study's samples (configurations x parameter points, all shards) and the estimated size of
  /// samples.csv (samples x columns x 24 bytes; it is assembled in memory). Beyond either the
  /// run is bad input naming the figure and the flag that raises it.
  double max_samples = 1e9;        ///< --max-samples
  double max_output_bytes = 8e9;   ///< --max-output-bytes
  /// The model route (study_evaluator.hpp). Simbody runs get their own folder (run id
  /// suffix -simbody): the routes agree to round-off, not to the last digit.
  ModelRoute route = ModelRoute::Kernel;
};

class StudyEvaluator;
/// The work bounds of StudyRunOptions against a study; throws UsageError (bad input) naming the
/// figure and the flag; `where` (the spec's file) starts the message.
void checkStudyBounds(const std::string& where, const StudyEvaluator& ev, const StudyRunOptions& o);

struct StudyRunResult {
  std::filesystem::path folder;
  long samples = 0;            ///< in this run folder (a shard's share)
  long computed = 0;           ///< computed by this invocation
  long resumed_chunks = 0;     ///< found finished (and whole) at the start
  long damaged_chunks = 0;     ///< found damaged at the start (truncated, emptied): recomputed
  bool already_complete = false;
};

/// Throws UsageError for a bad spec or options (before anything is written), std::runtime_error
/// when a sample fails (the finished chunks stay, for a resume).
StudyRunResult runStudy(const StudySpec& spec, const StudyRunOptions& options);

/// The user registries a spec's names were found in, as they are part of a study's identity:
/// "\n#systems <file> <fnv1a64>" per file (empty without registries). The run folder's
/// identity and the default run id (runStudy, opspace-mpi) include it; study merge requires the
/// shards' registries to be these files with these contents.
std::string systemsIdentity(const StudySpec& spec);

/// Joins complete shard folders of one study (same spec, every shard of one N exactly once)
/// into `out`: samples.csv identical to an unsharded run's, a manifest, the plot. Throws
/// UsageError naming the folder for a missing, duplicated or foreign shard.
StudyRunResult mergeStudyShards(const std::vector<std::filesystem::path>& shards, const std::filesystem::path& out,
                                bool plots, bool quiet);

/// "K/N" -> (K, N); throws UsageError.
std::pair<int, int> parseShard(const std::string& text);

}  // namespace opspace::studies
