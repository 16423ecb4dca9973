#pragma once
// One study's per-sample computation (issue #9): sample i -> (parameter point p, configuration
// j) with i = p * S + j (S configurations per parameter point, the same ones for every p), the
// model for p (built lazily and kept), the operational-space model at q_j, and the recorded
// quantities (analysis/sweep_quantities). Each thread owns one evaluator.

#include <Eigen/Core>
#include <map>
#include <set>
#include <memory>
#include <string>
#include <vector>

#include <opspace/analysis/sampling_ranges.hpp>
#include <opspace/model/robot_model.hpp>
#include <opspace/dynamics/operational_point.hpp>
#include <opspace/model.hpp>
#include <opspace/studies/study_spec.hpp>
#include <opspace/studies/sweep_sampler.hpp>

namespace opspace::studies {


class StudyEvaluator {
 public:
  /// Builds the first parameter point's model and checks the whole spec against it (unknown
  /// tip, coordinate, range, task, direction, ...): every such problem is a UsageError naming
  /// the spec file, the line and the key.
  explicit StudyEvaluator(const StudySpec& spec, ModelRoute route = ModelRoute::Kernel);
  ~StudyEvaluator();

  long total() const { return parameter_points_ * sampler_->configurations(); }
  long configurationsPerPoint() const { return sampler_->configurations(); }
  /// The number of parameter points (the product of the [[parameter]] list lengths).
  double parameterPoints() const { return static_cast<double>(parameter_points_); }
  const std::vector<std::string>& columns() const { return columns_; }
  /// The row of sample i (columns().size() values). Throws std::runtime_error naming the
  /// sample and the column for a NaN.
  void evaluate(long i, std::vector<double>& row);
  /// The inputs for the manifest, as JSON text: the model file(s) and hashes, the coordinates
  /// and ranges.
  std::string describe() const;
  /// "kernel (...)" or "simbody (why)", as the manifest records it.
  std::string modelRoute() const;
  /// The model's warnings (inertia repairs, ignored tags) and the sweep's (a revolute range of
  /// more than a turn swept over [-pi, pi]); runStudy prints them and the manifest keeps them.
  const std::vector<std::string>& warnings() const { return warnings_; }
  /// A prismatic joint's limits wider than this (m) are placeholders, not a range to sweep.
  static constexpr double kPlaceholderTravel = opspace::kPlaceholderTravel;  // analysis/sampling_ranges

 private:
  struct Point;
  Point& point(long p);
  /// The arm or macro/mini system as described (no parameter applied), loaded once.
  const Point& unedited();
  std::vector<double> parameterValues(long p) const;

  StudySpec spec_;
  ModelRoute route_ = ModelRoute::Kernel;
  long parameter_points_ = 1;
  std::map<long, std::unique_ptr<Point>> points_;
  std::unique_ptr<Point> unedited_;
  std::unique_ptr<SweepSampler> sampler_;
  std::vector<std::string> columns_;
  std::vector<std::string> coordinate_names_;
  std::set<int> prismatic_;  ///< coordinates that are lengths
  std::vector<std::string> warnings_;
  SweepDomain domain_;
};

}  // namespace opspace::studies
