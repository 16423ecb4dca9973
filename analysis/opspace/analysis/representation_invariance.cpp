#include <opspace/analysis/representation_invariance.hpp>

#include <Simbody.h>

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <random>

#include <opspace/dynamics/task_coordinates.hpp>

namespace opspace {
namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();

double maxAbs(const Eigen::MatrixXd& m) { return m.size() ? m.cwiseAbs().maxCoeff() : 0.0; }

/// max |a - b| / scale, with scale the largest entry of either (or `scale` if larger).
double relative(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, double scale = 0.0) {
  scale = std::max({scale, maxAbs(a), maxAbs(b)});
  return scale > 0 ? maxAbs(a - b) / scale : 0.0;
}

/// Moore-Penrose pseudo-inverse of a symmetric positive semi-definite matrix of known rank.
Eigen::MatrixXd pseudoInverse(const Eigen::MatrixXd& M, int rank) {
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(M, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::VectorXd s = svd.singularValues();
  Eigen::VectorXd s_inv = Eigen::VectorXd::Zero(s.size());
  for (int i = 0; i < rank; ++i) s_inv(i) = 1.0 / s(i);
  return svd.matrixV() * s_inv.asDiagonal() * svd.matrixU().transpose();
}

}  // namespace

std::string RepresentationInvariance::status() const {
  if (representation_singular) return "representation-singular";
  if (dynamics_singular) return "dynamics-singular";
  return passed() ? "ok" : "FAILED";
}

std::vector<std::pair<std::string, InvarianceCheck>> RepresentationInvariance::checks() const {
  return {{"eq7_vs_direct", eq7_vs_direct}, {"back_to_basic", back_to_basic},
          {"kinetic_energy", kinetic_energy}, {"mu_vs_direct", mu_vs_direct},
          {"p_vs_direct", p_vs_direct},       {"force_round_trip", force_round_trip}};
}

bool RepresentationInvariance::passed() const {
  if (representation_singular || dynamics_singular) return true;
  for (const auto& [name, c] : checks())
    if (!c.passed()) return false;
  return true;
}

bool InvarianceReport::passed() const {
  for (const auto& r : rows)
    if (!r.passed()) return false;
  return !non_redundant || joint_vs_task_energy.passed();
}

InvarianceReport checkRepresentationInvariance(const OperationalSpaceModel& basic, const OperationalPoint& point,
                                               const Eigen::VectorXd& qdot,
                                               const std::vector<OrientationRepresentation>& representations) {
  InvarianceReport report;
  const Eigen::VectorXd theta = basic.task.J * qdot;
  const Eigen::MatrixXd& A = basic.joint.A;
  const auto lu_A = A.partialPivLu();
  report.joint_kinetic_energy = 0.5 * qdot.dot(A * qdot);
  if (basic.Lambda) {
    report.basic_kinetic_energy = 0.5 * theta.dot(*basic.Lambda * theta);
    report.non_redundant = basic.task.J.rows() == 6 && A.rows() == 6;
    if (report.non_redundant) {
      report.joint_vs_task_energy.residual =
          std::abs(report.basic_kinetic_energy - report.joint_kinetic_energy) /
          std::max(report.joint_kinetic_energy, std::numeric_limits<double>::min());
      report.joint_vs_task_energy.tolerance = 64.0 * 6 * kEps * basic.cond_Lambda_inv;
    }
  }
  for (const auto& rep : representations) {
    RepresentationInvariance row;
    row.representation = rep.name();
    TaskCoordinates tc;
    computeTaskCoordinates(basic, point, qdot, rep, tc);
    row.margin = tc.margin;
    row.representation_singular = tc.representation_singular;
    row.dynamics_singular = !basic.Lambda;
    if (row.representation_singular || row.dynamics_singular || !tc.Lambda) {
      report.rows.push_back(row);
      continue;
    }
    const Eigen::MatrixXd& E = *tc.E;
    const Eigen::MatrixXd& Ep = tc.E_plus;
    const Eigen::MatrixXd& L = *tc.Lambda;
    const Eigen::MatrixXd& Lo = *basic.Lambda;
    const int m = static_cast<int>(basic.task.J.rows()), mx = static_cast<int>(E.rows());
    // Routes that invert Lambda^-1 lose cond(Lambda_x^-1) ~ cond(Lambda_o^-1) / margin^2 digits;
    // pure changes of coordinates lose 1 / margin^2 (E^+ E = I is exact only to eps cond(E)).
    const double tol_inverse = 64.0 * mx * kEps * basic.cond_Lambda_inv / (tc.margin * tc.margin);
    const double tol_map = 64.0 * mx * kEps / (tc.margin * tc.margin);
    auto inverse = [tol_inverse](double residual) { return InvarianceCheck{residual, tol_inverse}; };
    auto map = [tol_map](double residual) { return InvarianceCheck{residual, tol_map}; };

    // (a) the direct route from J = E J_o.
    const Eigen::MatrixXd AinvJt = lu_A.solve(tc.J->transpose());
    const Eigen::MatrixXd Linv_x = *tc.J * AinvJt;
    const Eigen::MatrixXd L_direct = rep.minimal() ? Eigen::MatrixXd(Linv_x.fullPivLu().inverse())
                                                   : pseudoInverse(Linv_x, m);
    row.eq7_vs_direct = inverse(relative(L, L_direct));
    // (b) back to the basic model.
    row.back_to_basic = map(relative(E.transpose() * L * E, Lo));
    // (c) kinetic energy.
    const double ke_x = 0.5 * tc.xdot.dot(L * tc.xdot);
    // Relative to the largest energy this speed could carry, 1/2 |theta|^2 lambda_max(Lambda_o).
    const double ke_scale = 0.5 * theta.squaredNorm() * basic.Lambda_eigenvalues->maxCoeff();
    row.kinetic_energy = map(ke_scale > 0 ? std::abs(ke_x - report.basic_kinetic_energy) / ke_scale : 0.0);
    // mu and p from the direct route.
    const Eigen::MatrixXd Jbar_x = AinvJt * L_direct;
    const Eigen::VectorXd mu_direct = Jbar_x.transpose() * basic.joint.b - L_direct * *tc.Jdot_qdot;
    const Eigen::VectorXd p_direct = Jbar_x.transpose() * basic.joint.g;
    const double mu_scale = std::max({maxAbs(Ep.transpose() * *basic.mu), maxAbs(L * (*tc.E_dot * theta)),
                                      maxAbs(Jbar_x.transpose() * basic.joint.b), maxAbs(L_direct * *tc.Jdot_qdot)});
    row.mu_vs_direct = inverse(relative(*tc.mu, mu_direct, mu_scale));
    row.p_vs_direct = inverse(relative(*tc.p, p_direct, maxAbs(Ep.transpose() * *basic.p)));
    // eq. (8) both ways, and the power.
    const Eigen::VectorXd F_o = Lo * theta + *basic.p;
    const Eigen::VectorXd F = coordinateForceFromBasicForce(Ep, F_o);
    const double power_scale = std::max(F.norm() * tc.xdot.norm(), F_o.norm() * theta.norm());
    row.force_round_trip = map(std::max(relative(basicForceFromCoordinateForce(E, F), F_o),
                                          power_scale > 0 ? std::abs(F.dot(tc.xdot) - F_o.dot(theta)) / power_scale : 0.0));
    report.rows.push_back(row);
  }
  return report;
}

bool InvarianceSweep::passed() const {
  for (const auto& r : rows)
    if (r.failed) return false;
  return true;
}

InvarianceSweep sweepRepresentationInvariance(const RobotModel& model, const OperationalPoint& point,
                                              const InvarianceSweepOptions& options) {
  std::mt19937 rng(options.seed);
  auto uniform = [&rng](double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); };
  const Eigen::VectorXd lo = model.lowerLimits(), hi = model.upperLimits();
  auto finite_or = [](double v, double fallback) { return std::isfinite(v) ? v : fallback; };

  std::vector<std::pair<Eigen::VectorXd, OperationalPoint>> cases;
  for (int k = 0; k < options.random_samples; ++k) {
    Eigen::VectorXd q(model.nq());
    for (int i = 0; i < model.nq(); ++i) q(i) = uniform(finite_or(lo(i), -M_PI), finite_or(hi(i), M_PI));
    cases.emplace_back(q, point);
  }
  Eigen::VectorXd at_lo(model.nq()), at_hi(model.nq());
  for (int i = 0; i < model.nq(); ++i) {
    at_lo(i) = finite_or(lo(i), -M_PI);
    at_hi(i) = finite_or(hi(i), M_PI);
  }
  cases.emplace_back(at_lo, point);
  cases.emplace_back(at_hi, point);

  SimTK::State state = model.defaultState();
  OperationalSpaceModel basic;
  if (options.include_singular_frames && options.random_samples > 0) {
    // Task frames that put R_TL exactly at a representation singularity: R_BT = R_BL R_TL^T.
    model.setState(state, cases.front().first, Eigen::VectorXd::Zero(model.nv()));
    computeOperationalSpaceModel(model, state, point, {}, basic);
    const Eigen::Matrix3d R_BL = basic.task.R_BL;
    const Eigen::Matrix3d targets[] = {
        Eigen::Matrix3d::Identity(),
        Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()).toRotationMatrix(),
        Eigen::AngleAxisd(M_PI, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix()};
    for (const auto& R_TL : targets) {
      OperationalPoint p = point;
      p.R_BT = R_BL * R_TL.transpose();
      cases.emplace_back(cases.front().first, p);
    }
  }

  InvarianceSweep sweep;
  sweep.seed = options.seed;
  sweep.samples = static_cast<int>(cases.size());
  std::map<std::string, InvarianceSweep::Row> rows;
  std::map<std::string, std::map<std::string, std::pair<double, double>>> worst;  // rep -> check -> (ratio, residual)
  int done = 0;
  for (const auto& [q, p] : cases) {
    Eigen::VectorXd qd(model.nv());
    for (int i = 0; i < model.nv(); ++i) qd(i) = uniform(-options.qdot_scale, options.qdot_scale);
    model.setState(state, q, qd);
    computeOperationalSpaceModel(model, state, p, {}, basic);
    const InvarianceReport report = checkRepresentationInvariance(basic, p, qd);
    for (const auto& r : report.rows) {
      auto& row = rows[r.representation];
      row.representation = r.representation;
      ++row.evaluated;
      if (r.representation_singular) ++row.representation_singular;
      if (r.dynamics_singular) ++row.dynamics_singular;
      if (!r.passed()) ++row.failed;
      if (r.representation_singular || r.dynamics_singular) continue;
      for (const auto& [name, c] : r.checks()) {
        auto& w = worst[r.representation][name];
        w.first = std::max(w.first, c.tolerance > 0 ? c.residual / c.tolerance : 0.0);
        w.second = std::max(w.second, c.residual);
      }
    }
    if (options.progress) options.progress(++done, sweep.samples);
  }
  for (const auto& rep : OrientationRepresentation::all()) {
    auto it = rows.find(rep.name());
    if (it == rows.end()) continue;
    InvarianceSweep::Row row = it->second;
    for (const auto& [name, w] : worst[rep.name()]) {
      row.worst_ratio.emplace_back(name, w.first);
      row.worst_residual.emplace_back(name, w.second);
    }
    sweep.rows.push_back(row);
  }
  return sweep;
}

}  // namespace opspace
