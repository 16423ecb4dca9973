// Sweep throughput of the study engine (issue #9; docs/studies.md), for the 7-DOF arm's
// Lambda-eigenvalue study (studies/specs/panda_lambda_eigenvalues.toml), in one run:
//   BM_OpspaceModelOnlyFixedQ  the baseline: the operational-space model alone, at a new
//                         configuration each time (what every sample needs at least)
//   BM_StudySample/R      one sample through the engine: the configuration from its index, the
//                         model, the recorded quantities (eigenvalues, condition numbers, the
//                         ellipsoid) and the NaN check; R = kernel (the default model route,
//                         issue #10) or simbody (the route before it)
//   BM_StudyChunk/R       a whole 500-sample chunk including the CSV text
//   BM_ParameterPoint/parse  a mass sweep's parameter point as a text route must at least do it:
//                         the URDF parsed again (panda; the composed spatial_3r_on_puma), the
//                         rewrite of its numbers not counted (the baseline)
//   BM_ParameterPoint/edit   the same point as the study engine builds it: the loaded model's
//                         masses edited in memory (RobotModel::withInertialEdit)
// Samples per second per core = items_per_second (one thread). Report the ratios.
//   ./build/studies/benchmarks/bench_study --benchmark_repetitions=5 --benchmark_report_aggregates_only=true

#include <Simbody.h>
#include <benchmark/benchmark.h>

#include <charconv>
#include <fstream>
#include <iterator>
#include <string>

#include <opspace/dynamics/operational_space_model.hpp>
#include <opspace/model/macro_mini.hpp>
#include <opspace/systems/macro_mini_systems.hpp>
#include <opspace/systems/shipped_robots.hpp>
#include <opspace/studies/study_evaluator.hpp>
#include <opspace/studies/study_spec.hpp>

namespace {

using namespace opspace;
using namespace opspace::studies;

StudySpec pandaSpec() { return parseStudySpec(resolveStudySpec("panda_lambda_eigenvalues")); }

void BM_OpspaceModelOnlyFixedQ(benchmark::State& st) {
  const RobotModel model = RobotModel::fromUrdfFile(resolveRobot("panda"));
  SimTK::State s = model.defaultState();
  OperationalPoint P;
  P.link = "panda_link8";
  P.p_L = Eigen::Vector3d(0, 0, 0.1);
  OperationalSpaceModel osm;
  Eigen::VectorXd q(7);
  q << 0.1, -0.6, 0.2, -2.0, 0.3, 1.5, 0.7;
  long i = 0;
  for (auto _ : st) {
    q(0) = 0.1 + 1e-6 * static_cast<double>(i++ % 1000);  // a new configuration every time
    model.setState(s, q, Eigen::VectorXd::Zero(7));
    computeOperationalSpaceModel(model, s, P, OperationalSpaceOptions(), osm);
    benchmark::DoNotOptimize(osm.Lambda_inv.data());
  }
  st.SetItemsProcessed(st.iterations());
}

void BM_StudySample(benchmark::State& st, ModelRoute route) {
  StudyEvaluator ev(pandaSpec(), route);
  std::vector<double> row;
  long i = 0;
  for (auto _ : st) {
    ev.evaluate(i++ % ev.total(), row);
    benchmark::DoNotOptimize(row.data());
  }
  st.SetItemsProcessed(st.iterations());
}

void BM_StudyChunk(benchmark::State& st, ModelRoute route) {
  StudyEvaluator ev(pandaSpec(), route);
  std::vector<double> row;
  std::string text;
  long base = 0;
  for (auto _ : st) {
    text.clear();
    for (long i = base; i < base + 500; ++i) {
      ev.evaluate(i % ev.total(), row);
      for (size_t c = 0; c < row.size(); ++c) {
        char buf[32];
        const auto r = std::to_chars(buf, buf + sizeof buf, row[c]);
        if (c) text += ',';
        text.append(buf, r.ptr);
      }
      text += '\n';
    }
    base += 500;
    benchmark::DoNotOptimize(text.data());
  }
  st.SetItemsProcessed(st.iterations() * 500);
}

// The URDF text of a shipped robot or of a composed macro/mini system.
std::string systemXml(const std::string& name) {
  if (name == "panda") {
    std::ifstream in(resolveRobot("panda"), std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  }
  return composeMacroMini(findShippedMacroMini(name).spec).urdf_xml;
}

void BM_ParameterPoint(benchmark::State& st, const char* system, bool edit) {
  const std::string xml = systemXml(system);
  const RobotModel base = RobotModel::fromUrdfString(xml, system);
  InertialEdit e;
  long i = 0;
  for (auto _ : st) {
    e.scale = 1.0 + 1e-3 * static_cast<double>(++i % 100);
    if (edit) {
      RobotModel m = base.withInertialEdit(e);
      benchmark::DoNotOptimize(&m);
    } else {
      RobotModel m = RobotModel::fromUrdfString(xml, system);
      benchmark::DoNotOptimize(&m);
    }
  }
  st.SetItemsProcessed(st.iterations());
}

}  // namespace

BENCHMARK(BM_OpspaceModelOnlyFixedQ);
BENCHMARK_CAPTURE(BM_ParameterPoint, panda_parse, "panda", false)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_ParameterPoint, panda_edit, "panda", true)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_ParameterPoint, macro_mini_parse, "spatial_3r_on_puma", false)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_ParameterPoint, macro_mini_edit, "spatial_3r_on_puma", true)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_StudySample, kernel, ModelRoute::Kernel);
BENCHMARK_CAPTURE(BM_StudySample, simbody, ModelRoute::Simbody);
BENCHMARK_CAPTURE(BM_StudyChunk, kernel, ModelRoute::Kernel)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_StudyChunk, simbody, ModelRoute::Simbody)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
