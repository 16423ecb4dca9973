// Claim "invariance" (§3.2, eqs. 3, 4, 7): see claims.hpp.

#include <Eigen/Eigenvalues>
#include <Simbody.h>

#include <cmath>
#include <iomanip>
#include <limits>
#include <random>
#include <sstream>

#include <opspace/analysis/representation_invariance.hpp>
#include <opspace/dynamics/task_jacobian.hpp>
#include <opspace/studies/paper/claims.hpp>
#include <opspace/studies/paper/detail/claim_format.hpp>
#include <opspace/studies/paper/detail/claim_tolerance.hpp>
#include <opspace/systems/shipped_robots.hpp>

namespace opspace::studies::paper {
namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();
/// Samples whose orientation block is this close to a representation singularity are counted,
/// not judged: the finite-difference tolerances grow like 1 / margin^2 and 1 / margin^3 and would
/// reach 1e-4 and 1e-3 here (at 1e-2 the Edot one would be 1, and a dropped Edot could pass).
constexpr double kMinMargin = 0.1;

using detail::maxAbs;

/// x at q from Simbody's frame kinematics and the representation's definition x(R): the
/// linear rows from the point's position in the task frame, the orientation block from
/// fromRotation(R_TL) on the branch nearest `reference` (same layout as TaskCoordinates::x).
Eigen::VectorXd coordinatesAt(const RobotModel& model, SimTK::State& state, const OperationalPoint& point,
                              const OrientationRepresentation& rep, const Eigen::VectorXd& q, const Eigen::VectorXd& reference) {
  model.setState(state, q, Eigen::VectorXd::Zero(model.nv()));
  TaskKinematics kin;
  computeTaskKinematics(model, state, point, kin);
  const int k = rotationBlock(point.task), mr = rep.size();
  const Eigen::Vector3d p_T = point.R_BT.transpose() * kin.p_BP;
  const Eigen::VectorXd ref_r = reference.segment(k, mr);
  const Eigen::VectorXd xr = rep.fromRotation(point.R_BT.transpose() * kin.R_BL, &ref_r);
  Eigen::VectorXd x(reference.size());
  for (int i = 0, j = 0; i < point.task.size(); ++i) {
    if (i == k) {
      x.segment(j, mr) = xr;
      j += mr;
      i += 2;
    } else {
      x(j++) = p_T(point.task.rows[i]);
    }
  }
  return x;
}

struct Arm {
  std::string robot, tip;
  Eigen::Vector3d point;
};

}  // namespace

ClaimResult invarianceClaim(const PaperImplementation& impl, const ClaimOptions& options) {
  ClaimResult c = headedClaim("invariance");
  c.command = "opspace paper (claim invariance); opspace invariance puma560 --tip link6";
  c.checks = {
      {"E_finite_differences",
       "|xdot - (x(q + h qdot) - x(q - h qdot)) / 2h| / max(|xdot|, |J_o qdot|), xdot = E J_o qdot, against "
       "1e-6 / margin^2"},
      {"Edot_finite_differences",
       "max |Edot - (E(q + h qdot) - E(q - h qdot)) / 2h| / max(|Edot_fd|, |E| |xdot|) against 1e-6 / margin^3"},
      {"eq3_forward_dynamics",
       "max |Lambda(x) xddot + mu(x) + p(x) - F| / max(|F|, |Lambda xddot|, |mu|, |p|), xddot the second difference "
       "of x(q(t)), q(t) = q + t qdot + t^2/2 qddot, qddot from Simbody under Gamma = J^T F, against 10 |Lambda| times "
       "the difference's estimated error / that scale + 64 n eps cond(A) cond(Lambda^-1)"},
      {"section_3_2_comparisons",
       "eq. 7 against (J A^-1 J^T)^-1, E^T Lambda E = Lambda_o, kinetic energy, mu and p against the direct route, eq. 8 "
       "(analysis/representation_invariance on the library's own routes: no PaperImplementation hook reaches it), "
       "residual / tolerance against 1"},
  };
  ClaimCheck &e_fd = c.checks[0], &edot_fd = c.checks[1], &eq3 = c.checks[2];
  const std::vector<Arm> arms = {{"puma560", "link6", Eigen::Vector3d::Zero()},
                                 {"panda", "panda_link8", Eigen::Vector3d(0, 0, 0.1)}};
  std::ostringstream table;
  table << std::left << std::setw(10) << "robot" << std::setw(12) << "represent." << std::right << std::setw(8) << "judged"
        << std::setw(10) << "rep.-sing";
  for (const auto& k : c.checks) table << std::setw(24) << k.name;
  table << "\n" << std::setw(40) << "" << "(worst residual / tolerance)\n";
  std::mt19937 rng(options.seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  long total = 0;
  for (const Arm& arm : arms) {
    const ShippedRobot shipped = findShippedRobot(arm.robot);
    const RobotModel model = RobotModel::fromUrdfFile(shipped.urdf_path);
    OperationalPoint point;
    point.link = arm.tip;
    point.p_L = arm.point;
    point.task = TaskSelection::full();
    const Model api = Model::referencing(model, {point});
    const auto samples = claimSamples(model, &shipped.nominal_q, options.samples, options.seed);
    InvarianceSweepOptions sweep_options;
    sweep_options.random_samples = options.samples;
    sweep_options.seed = options.seed;
    const InvarianceSweep sweep = sweepRepresentationInvariance(model, point, sweep_options);
    SimTK::State state = model.defaultState();
    for (const auto& rep : OrientationRepresentation::all()) {
      std::vector<ClaimCheck> mine;
      for (const auto& k : c.checks) mine.push_back(ClaimCheck{k.name, k.what});
      long rep_singular = 0;
      auto both = [&](int i, double residual, double tolerance, const std::string& at) {
        c.checks[i].record(residual, tolerance, at);
        mine[i].record(residual, tolerance, at);
      };
      for (const auto& s : samples) {
        ++total;
        const std::string at = arm.robot + " " + rep.name() + ", " + s.label;
        const OperationalSpaceModel basic = impl.operational_space(api, s.q, s.qdot);
        TaskCoordinates tc;
        impl.task_coordinates(basic, point, s.qdot, rep, nullptr, tc);
        if (tc.representation_singular || tc.margin < kMinMargin || !tc.E || !tc.E_dot || !tc.J) {
          ++rep_singular;
          for (auto* k : {&e_fd, &edot_fd, &eq3}) ++k->skipped;
          continue;
        }
        const double margin = tc.margin;
        const double speed = std::max(1.0, s.qdot.cwiseAbs().maxCoeff());
        // E: x_dot = E J_o qdot against the central difference of x(q(t)), q(t) = q + t qdot.
        {
          const double h = 1e-6 / speed;
          const Eigen::VectorXd xp = coordinatesAt(model, state, point, rep, s.q + h * s.qdot, tc.x);
          const Eigen::VectorXd xm = coordinatesAt(model, state, point, rep, s.q - h * s.qdot, tc.x);
          const Eigen::VectorXd fd = (xp - xm) / (2 * h);
          const Eigen::VectorXd theta = basic.task.J * s.qdot;
          const double scale = std::max({fd.cwiseAbs().maxCoeff(), theta.cwiseAbs().maxCoeff(), 1e-12});
          both(0, (tc.xdot - fd).cwiseAbs().maxCoeff() / scale, 1e-6 / (margin * margin), at);
        }
        // Edot against the central difference of E (the route's own E) along the same path.
        {
          const double h = 1e-5 / speed;
          TaskCoordinates tp, tm;
          impl.task_coordinates(impl.operational_space(api, s.q + h * s.qdot, s.qdot), point, s.qdot, rep, &tc.x, tp);
          impl.task_coordinates(impl.operational_space(api, s.q - h * s.qdot, s.qdot), point, s.qdot, rep, &tc.x, tm);
          if (!tp.E || !tm.E) {
            both(1, std::numeric_limits<double>::infinity(), 1.0, at + " (no E at q +- h qdot)");
          } else {
            const Eigen::MatrixXd fd = (*tp.E - *tm.E) / (2 * h);
            const double scale = std::max({maxAbs(fd), maxAbs(*tc.E) * tc.xdot.cwiseAbs().maxCoeff(), 1e-12});
            both(1, maxAbs(*tc.E_dot - fd) / scale, 1e-6 / (margin * margin * margin), at);
          }
        }
        // eq. 3 in x against Simbody's forward dynamics.
        if (basic.singular || !tc.Lambda || !tc.mu || !tc.p) {
          ++eq3.skipped;
          ++mine[2].skipped;
        } else {
          const int m = point.task.size();
          Eigen::VectorXd Fo(m);
          for (int i = 0; i < m; ++i) Fo(i) = normal(rng);
          // A force in the tangent space of x (all of it for the minimal sets): F = E^+T F_o.
          Eigen::VectorXd F = tc.E_plus.transpose() * Fo;
          F *= std::max(1.0, tc.p->cwiseAbs().maxCoeff()) / std::max(F.cwiseAbs().maxCoeff(), 1e-300);
          model.setState(state, s.q, s.qdot);
          model.setJointForces(state, tc.J->transpose() * F);
          model.system().realize(state, SimTK::Stage::Acceleration);
          const Eigen::VectorXd qddot = model.qddot(state);
          const double rate = std::max({1.0, s.qdot.cwiseAbs().maxCoeff(), std::sqrt(qddot.cwiseAbs().maxCoeff())});
          auto second_difference = [&](double h) {
            auto at_t = [&](double t) {
              return coordinatesAt(model, state, point, rep, s.q + t * s.qdot + 0.5 * t * t * qddot, tc.x);
            };
            return Eigen::VectorXd((at_t(h) - 2.0 * at_t(0.0) + at_t(-h)) / (h * h));
          };
          const double h = 1e-4 / rate;
          const Eigen::VectorXd xddot = second_difference(h);
          // The difference's error: its change with the step (truncation) and 4 eps |x| / h^2.
          const double fd_error = (xddot - second_difference(2 * h)).cwiseAbs().maxCoeff() +
                                  4 * kEps * std::max(1.0, tc.x.cwiseAbs().maxCoeff()) / (h * h);
          const Eigen::VectorXd Lx = *tc.Lambda * xddot;
          const double scale = std::max({F.cwiseAbs().maxCoeff(), Lx.cwiseAbs().maxCoeff(), tc.mu->cwiseAbs().maxCoeff(),
                                         tc.p->cwiseAbs().maxCoeff()});
          const double tol = 10.0 * maxAbs(*tc.Lambda) * fd_error / scale + detail::dynamicsTolerance(basic);
          both(2, (Lx + *tc.mu + *tc.p - F).cwiseAbs().maxCoeff() / scale, tol, at);
        }
      }
      // The section 3.2 comparisons of analysis/representation_invariance (the library's routes).
      for (const auto& row : sweep.rows)
        if (row.representation == rep.name())
          for (const auto& [name, ratio] : row.worst_ratio)
            both(3, ratio, 1.0, arm.robot + " " + rep.name() + ", " + name + " (worst of the sweep)");
      table << std::left << std::setw(10) << arm.robot << std::setw(12) << rep.name() << std::right << std::setw(8)
            << mine[0].evaluated << std::setw(10) << rep_singular;
      for (const auto& k : mine) table << std::setw(24) << detail::ratioText(k);
      table << "\n";
    }
  }
  c.pass = c.allChecksPass();
  c.details = table.str();
  c.evidence = std::to_string(total) + " (configuration, representation) pairs; " + detail::worstSummary(c);
  return c;
}

}  // namespace opspace::studies::paper
