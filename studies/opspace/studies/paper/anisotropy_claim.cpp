// Claim "anisotropy" (§5.3): see claims.hpp.

#include <Eigen/SVD>

#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>

#include <opspace/studies/paper/claims.hpp>
#include <opspace/studies/paper/detail/claim_format.hpp>
#include <opspace/systems/shipped_robots.hpp>

namespace opspace::studies::paper {
namespace {

constexpr double kSlopeBand = 0.05;      ///< |slope + 2|
constexpr double kOrthogonalBand = 0.5;  ///< max / min - 1 of each orthogonal eigenvalue along the path

struct Approach {
  std::string robot, tip, task, joint;
  bool search;      ///< find the singular value of `joint` by minimizing sigma_min(J) over [lo, hi]
  double singular;  ///< otherwise: the joint value at the singularity
  double lo = 0, hi = 0;
};

double sigmaMin(const Eigen::MatrixXd& J) {
  const Eigen::VectorXd s = Eigen::JacobiSVD<Eigen::MatrixXd>(J).singularValues();
  return s(s.size() - 1);
}

}  // namespace

ClaimResult anisotropyClaim(const PaperImplementation& impl, const ClaimOptions&) {
  ClaimResult c = headedClaim("anisotropy");
  c.command = "opspace paper (claim anisotropy); opspace study run puma_anisotropy";
  c.checks = {
      {"singular_mass_slope", "|d log m_singular / d log sigma_min + 2| (least squares, sigma_min over three decades) against 0.05"},
      {"orthogonal_mass_bounded",
       "max over the eigenvalues of (U_perp^T Lambda^-1 U_perp)^-1 of (largest / smallest along the path - 1) against 0.5"},
  };
  // The PUMA's elbow: q3 = pi/2 + atan(a3 / d4) = 1.6176 (the end of the puma_elbow_stretch scenario), searched for in [1.1176, 2.1176].
  const std::vector<Approach> approaches = {{"planar_2r", "tip", "vx,vy", "joint2", false, 0.0},
                                            {"puma560", "link6", "position", "joint3", true, 0.0, 1.1176, 2.1176}};
  std::ostringstream table;
  table << std::left << std::setw(12) << "robot" << std::setw(10) << "joint" << std::right << std::setw(14) << "singular at"
        << std::setw(20) << "sigma_min range" << std::setw(22) << "m_singular range" << std::setw(10) << "slope"
        << std::setw(20) << "orthogonal change" << "\n";
  for (const Approach& ap : approaches) {
    const ShippedRobot shipped = findShippedRobot(ap.robot);
    const RobotModel model = RobotModel::fromUrdfFile(shipped.urdf_path);
    OperationalPoint point;
    point.link = ap.tip;
    point.task = TaskSelection::parse(ap.task);
    const Model api = Model::referencing(model, {point});
    const int j = model.joint(ap.joint).q_index;
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(model.nv());
    Eigen::VectorXd q = shipped.nominal_q;
    auto sigma_at = [&](double value) {
      Eigen::VectorXd qq = q;
      qq(j) = value;
      return sigmaMin(impl.operational_space(api, qq, zero).task.J);
    };
    double star = ap.singular;
    if (ap.search) {  // a coarse scan, then golden sections on sigma_min (|.|-shaped at the root)
      double best = std::numeric_limits<double>::infinity();
      const double step = (ap.hi - ap.lo) / 200;
      for (int k = 0; k <= 200; ++k) {
        const double v = ap.lo + step * k;
        const double s = sigma_at(v);
        if (s < best) best = s, star = v;
      }
      double lo = star - step, hi = star + step;
      const double g = 0.5 * (std::sqrt(5.0) - 1);
      for (int it = 0; it < 200 && hi - lo > 1e-14; ++it) {
        const double a = hi - g * (hi - lo), b = lo + g * (hi - lo);
        if (sigma_at(a) < sigma_at(b))
          hi = b;
        else
          lo = a;
      }
      star = 0.5 * (lo + hi);
    }
    // Along the path q_j = star + delta, delta = 1e-5 .. 1e-2 (13 points, log-spaced).
    std::vector<double> log_sigma, log_mass;
    Eigen::VectorXd perp_lo, perp_hi;
    double s_lo = std::numeric_limits<double>::infinity(), s_hi = 0, m_lo = s_lo, m_hi = 0;
    for (int k = 0; k <= 12; ++k) {
      const double delta = std::pow(10.0, -5.0 + 3.0 * k / 12.0);
      q(j) = star + delta;
      const OperationalSpaceModel osm = impl.operational_space(api, q, zero);
      const SingularInertia si = impl.singular_inertia(osm);
      log_sigma.push_back(std::log(si.sigma_min));
      log_mass.push_back(std::log(si.m_singular));
      s_lo = std::min(s_lo, si.sigma_min), s_hi = std::max(s_hi, si.sigma_min);
      m_lo = std::min(m_lo, si.m_singular), m_hi = std::max(m_hi, si.m_singular);
      const Eigen::VectorXd& perp = si.lambda_perp_eigenvalues;  // the masses of Lambda_perp
      if (k == 0) perp_lo = perp_hi = perp;
      perp_lo = perp_lo.cwiseMin(perp);
      perp_hi = perp_hi.cwiseMax(perp);
    }
    const double n = static_cast<double>(log_sigma.size());
    double sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (size_t i = 0; i < log_sigma.size(); ++i) {
      sx += log_sigma[i], sy += log_mass[i], sxx += log_sigma[i] * log_sigma[i], sxy += log_sigma[i] * log_mass[i];
    }
    const double slope = (n * sxy - sx * sy) / (n * sxx - sx * sx);
    const double change = perp_lo.size() ? (perp_hi.cwiseQuotient(perp_lo).maxCoeff() - 1.0) : 0.0;
    const std::string at = ap.robot + " " + ap.joint + " -> " + std::to_string(star);
    c.checks[0].record(std::abs(slope + 2.0), kSlopeBand, at);
    c.checks[1].record(change, kOrthogonalBand, at);
    char buf[256];
    std::snprintf(buf, sizeof buf, "%-12s%-10s%14.9f%9.2e..%9.2e%10.2e..%10.2e%10.4f%20.3g\n", ap.robot.c_str(), ap.joint.c_str(), star,
                  s_lo, s_hi, m_lo, m_hi, slope, change);
    table << buf;
  }
  c.pass = c.allChecksPass();
  c.details = table.str();
  c.evidence = detail::worstSummary(c);
  return c;
}

}  // namespace opspace::studies::paper
