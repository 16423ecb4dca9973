#pragma once
// The ranges a verifier samples random configurations from (theorem1 --samples, theorem2
// --samples, on shipped and user robots alike): the joint limits, with the rules a study's
// sweep ranges follow (studies/study_evaluator) for limits that are not a range:
//   no limit:                      -pi or pi rad, -1 or 1 m for a prismatic joint, on that side;
//   revolute wider than one turn:  one turn within the limits ([-pi, pi] when they hold it);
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
