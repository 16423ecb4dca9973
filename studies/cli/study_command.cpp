// `opspace study`: parametric studies (issue #9; studies/engine, docs/studies.md).
//   opspace study list                         the built-in studies (studies/specs/*.toml)
//   opspace study run NAME|SPEC [--systems FILE.toml] [--threads N] [--shard K/N] [--out DIR | --run-id ID] [--out-root DIR]
//                                             [--route kernel|simbody] [--no-plots] [--quiet]
//   opspace study merge --out DIR SHARD_DIR...  join the shards of one study
// Exit codes: 0 done, 1 a sample or the plot failed (finished chunks are kept), 2 bad input.

#include <CLI/CLI.hpp>

#include <iostream>
#include <memory>

#include "cli_common.hpp"
#include "inspect_command.hpp"
#include <opspace/studies/study_evaluator.hpp>
#include <opspace/studies/study_runner.hpp>
#include <opspace/studies/study_spec.hpp>
#include <opspace/studies/usage_error.hpp>

namespace opspace::studies::cli {
namespace {

struct StudyArgs {
  std::string spec, shard = "1/1", run_id, out, out_root = "notebooks-data", merge_out, route = "kernel";
  std::vector<std::string> merge_inputs, systems_files;
  int threads = 0;
  long samples = 0;
  double max_samples = StudyRunOptions{}.max_samples, max_output_bytes = StudyRunOptions{}.max_output_bytes;
  bool quiet = false, no_plots = false;
};

}  // namespace

std::function<int()> addStudyCommand(CLI::App& app) {
  auto args = std::make_shared<StudyArgs>();
  CLI::App* study = app.add_subcommand("study", "Parametric studies: configuration and parameter sweeps to CSV and plots");
  study->require_subcommand(1);
  CLI::App* list = study->add_subcommand("list", "List the built-in studies");
  CLI::App* run = study->add_subcommand("run", "Run (or resume) a study into notebooks-data/<study>/<run-id>/");
  run->add_option("spec", args->spec, "A built-in study's name or a spec file")->required();
  addSystemsOption(*run, args->systems_files);
  run->add_option("--threads", args->threads, "Worker threads (default: all cores); the results do not depend on it");
  run->add_option("--shard", args->shard, "Compute only shard K of N (K/N), into its own folder; join with `study merge`");
  run->add_option("--samples", args->samples, "Override the spec's [sweep] samples (random, halton)");
  run->add_option("--max-samples", args->max_samples, "Refuse a study of more samples than this (configurations x parameter points)")
      ->capture_default_str();
  run->add_option("--max-output-bytes", args->max_output_bytes, "Refuse a study whose samples.csv would be larger (samples x columns x 24 B)")
      ->capture_default_str();
  CLI::Option* run_id = run->add_option("--run-id", args->run_id, "The run folder's name (default: s<seed>-<spec hash>, so a rerun resumes)");
  CLI::Option* out = run->add_option("--out", args->out, "The run folder to create or resume (default <out-root>/<study>/<run-id>)")
                         ->excludes(run_id);
  run->add_option("--out-root", args->out_root, "Where the study folders go (default notebooks-data)")->excludes(out);
  run->add_option("--route", args->route,
                  "How arm and macro/mini models are computed: kernel (default; the lean operational-space kernel) or simbody "
                  "(Simbody's operators, the system of record)");
  run->add_flag("--no-plots", args->no_plots, "Skip the plot script");
  run->add_flag("--quiet", args->quiet, "No progress on stderr");
  CLI::App* merge = study->add_subcommand("merge", "Join the shard folders of one study into one run folder");
  merge->add_option("shards", args->merge_inputs, "The shard folders")->required();
  merge->add_option("--out", args->merge_out, "The merged run folder to create")->required();
  merge->add_flag("--no-plots", args->no_plots, "Skip the plot script");
  merge->add_flag("--quiet", args->quiet, "No messages on stderr");
  return [study, list, run, args]() -> int {
    if (!study->parsed()) return -1;
    if (list->parsed()) {
      for (const auto& name : builtinStudies()) {
        const StudySpec s = parseStudySpec(resolveStudySpec(name));
        std::cout << name << ": " << s.description << "\n";
      }
      return 0;
    }
    if (run->parsed()) {
      const StudySpec spec = parseStudySpec(resolveStudySpec(args->spec), SystemRegistry::withFiles(args->systems_files));
      StudyRunOptions o;
      o.out = args->out;
      o.out_root = args->out_root;
      o.run_id = args->run_id;
      o.threads = args->threads;
      o.samples = args->samples;
      o.max_samples = args->max_samples;
      o.max_output_bytes = args->max_output_bytes;
      try {
        o.route = parseModelRoute(args->route);
      } catch (const BadInput&) {
        throw UsageError("--route: expected kernel or simbody, got '" + args->route + "'");
      }
      std::tie(o.shard, o.shards) = parseShard(args->shard);
      o.quiet = args->quiet;
      o.plots = !args->no_plots;
      const StudyRunResult r = runStudy(spec, o);
      std::cout << r.folder.string() << "\n";
      return 0;
    }
    std::vector<std::filesystem::path> inputs(args->merge_inputs.begin(), args->merge_inputs.end());
    const StudyRunResult r = mergeStudyShards(inputs, args->merge_out, !args->no_plots, args->quiet);
    std::cout << r.folder.string() << "\n";
    return 0;
  };
}

}  // namespace opspace::studies::cli
