// A parametric study run from code (docs/studies.md): the same engine as `opspace study run`,
// with its checkpoints, threads and manifest. The spec here is written by the program: the
// Panda's smallest and largest effective masses over 2000 Halton configurations, for two
// scalings of the link masses. The samples are then read back and summarised.
//
//   study_from_code [OUT_ROOT]        (default: ./study-from-code)
#include <algorithm>
#include <fstream>
#include <iostream>

#include <opspace/opspace.hpp>
#include <opspace/studies/csv_table.hpp>
#include <opspace/studies/study_runner.hpp>
#include <opspace/studies/study_spec.hpp>

int main(int argc, char** argv) {
  try {
    const std::filesystem::path out_root = argc > 1 ? argv[1] : "study-from-code";
    std::filesystem::create_directories(out_root);
    const std::filesystem::path spec_path = out_root / "panda_effective_mass.toml";
    std::ofstream(spec_path) << R"([study]
name = "panda_effective_mass"
description = "Panda effective masses over Halton configurations, two mass scalings"
seed = 7
chunk = 500

[system]
type = "arm"
robot = "panda"
tip = "panda_link8"
point = [0.0, 0.0, 0.1]
task = "full"

[sweep]
method = "halton"
samples = 2000
coordinates = "all"

[[parameter]]
name = "mass_scale"
values = [1.0, 2.0]

[record]
quantities = ["lambda_eigenvalues"]
)";
    const opspace::studies::StudySpec spec = opspace::studies::parseStudySpec(spec_path.string());
    opspace::studies::StudyRunOptions options;
    options.out_root = out_root;
    options.quiet = true;
    options.plots = false;
    const opspace::studies::StudyRunResult run = opspace::studies::runStudy(spec, options);
    std::cout << "study folder: " << run.folder.string() << " (" << run.samples << " samples, " << run.computed
              << " computed now)\n";

    const opspace::studies::CsvTable table = opspace::studies::readCsvTable((run.folder / "samples.csv").string());
    for (const double scale : {1.0, 2.0}) {
      double lo = 1e300, hi = 0;
      for (size_t r = 0; r < table.rows.size(); ++r) {
        if (table.at(r, "param_mass_scale") != scale) continue;
        lo = std::min(lo, table.at(r, "lambda_1"));
        hi = std::max(hi, table.at(r, "lambda_6"));
      }
      std::cout << "mass_scale " << scale << ": eigenvalues of Lambda from " << lo << " to " << hi << "\n";
    }
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "study_from_code: " << e.what() << "\n";
    return opspace::exitCode(e);
  }
}
