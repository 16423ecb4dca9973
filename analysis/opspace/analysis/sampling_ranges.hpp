#pragma once
// The ranges a verifier samples random configurations from (theorem1 --samples, theorem2
// --samples, the paper's sampled claims; shipped and user robots alike): the joint limits,
// with rules like those of a study's sweep ranges (studies/study_evaluator) for limits that
// are not a range:
//   no limit:                      -pi or pi rad, -1 or 1 m for a prismatic joint, on that side;
//   revolute wider than two turns: one turn within the limits ([-pi, pi] when they hold it);
//                                  (a study sweeps one turn already beyond one: a sweep wants
//                                  a turn, a verifier the real limits of a 1.5-turn wrist)
//   prismatic placeholder limits   (a mobile base's +-999999 m, wider than 100 m): 1 m either
//                                  side of the point of the range nearest 0;
//   zero width:                    that one value (the joint is held).
// Each adjustment is described in `notes`, for the command's warnings and manifest.

#include <Eigen/Core>
#include <string>
#include <vector>

#include <opspace/model/robot_model.hpp>

namespace opspace {

struct SamplingRanges {
  Eigen::VectorXd lo, hi;          ///< per independent coordinate
  std::vector<std::string> notes;  ///< one per coordinate whose limits were not used as they are
};

/// A prismatic joint's limits wider than this (m) are placeholders, not a range to sample.
constexpr double kPlaceholderTravel = 100.0;

SamplingRanges samplingRanges(const RobotModel& model);

}  // namespace opspace
