#pragma once
// The algorithms on a Model/Data pair, as free functions.
//
//   compute(model, data, q, qdot [, options])
//     A, b, g (eq. 1), J_o, J, Jdot qdot (eqs. 4-5), Lambda^-1 (eq. 17), Lambda, Jbar (eq. 21),
//     N^T (eq. 26), mu (eq. 23), p (eq. 24) of every operational point of the model, into
//     data.result(i). On the kernel route the joint-space pass (poses, A = L L^T, b, g) runs
//     once for all points; the report uses the kernel's own factors (no second factorisation).
//     Near a singularity it follows options.inverse, never NaN.
//
// Errors: BadInput for q or qdot of the wrong size or not finite, or a Data made for another
// model; Singular when A is not positive definite.

#include <Eigen/Core>

#include <opspace/data.hpp>
#include <opspace/dynamics/operational_space_model.hpp>
#include <opspace/model.hpp>

namespace SimTK {
class State;
}

namespace opspace {

void compute(const Model& model, Data& data, const Eigen::Ref<const Eigen::VectorXd>& q,
             const Eigen::Ref<const Eigen::VectorXd>& qdot, const OperationalSpaceOptions& options = {});

/// The same at a Simbody state of model.robot() realized to Stage::Velocity (a simulation's
/// state): the Simbody route reads it directly, the kernel route reads q and qdot from it.
void compute(const Model& model, Data& data, const SimTK::State& state, const OperationalSpaceOptions& options = {});

}  // namespace opspace
