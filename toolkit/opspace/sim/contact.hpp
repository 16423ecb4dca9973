#pragma once
// Compliant contact between points on a link and a rigid environment surface, and a
// force/torque sensor that reads the resulting wrench.
//
// Contact law (per contact point p with velocity v, surface normal n at the point, pointing out
// of the surface):
//   penetration   delta = d - n.p (plane n.x = d)   or   R - |p - c| (solid sphere, n = (p-c)/|p-c|)
//   rate          delta_dot = -n.v
//   normal force  f_n = max(0, k delta + c delta_dot)  when delta > 0, else 0   (no adhesion)
//   tangential    f_t = -min(c_t |v_t|, mu f_n) v_t / |v_t|  (viscous, capped by Coulomb's mu f_n)
//   force on the link at p:  f = f_n n + f_t
//   stored energy 1/2 k delta^2 (reported as potential energy; the dampers dissipate)
// It is a SimTK::Force::Custom element, so every integrator (SUNDIALS or Simbody's) sees the
// same continuous force.

#include <Eigen/Core>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <opspace/model/robot_model.hpp>

namespace SimTK {
class State;
}

namespace opspace {

struct ContactSurface {
  enum class Shape { Plane, Sphere };
  std::string name;
  Shape shape = Shape::Plane;
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< plane: unit normal out of the surface
  double offset = 0.0;                                ///< plane: n.x = offset
  Eigen::Vector3d center = Eigen::Vector3d::Zero();   ///< sphere
  double radius = 0.0;                                ///< sphere
  double stiffness = 1e4;                             ///< k, N/m
  double damping = 100.0;                             ///< c, N s/m
  double friction = 0.0;                              ///< mu (0: frictionless)
  double tangential_damping = 0.0;                    ///< c_t, N s/m
};

struct ContactPoints {
  std::string link;
  std::vector<Eigen::Vector3d> points;  ///< in the link frame
};

/// The environment: surfaces and the link points that can touch them. Create it, add
/// extension() to ModelOptions::extensions, load the model; then query it with states of that
/// model. The object must outlive the model's use of it (the force element refers to it).
class ContactModel : public std::enable_shared_from_this<ContactModel> {
 public:
  /// Throws std::invalid_argument for a non-unit normal, a non-positive radius, a negative
  /// stiffness/damping/friction, or no points.
  static std::shared_ptr<ContactModel> create(std::vector<ContactSurface> surfaces, std::vector<ContactPoints> points);

  std::function<void(const ModelBuild&)> extension();

  /// Sum over the contact points on `link` of the contact forces, and their moment about the
  /// point `p_L` of the link, both expressed in the link frame (`in_link_frame`) or in the base
  /// frame. [f; m].
  Eigen::Matrix<double, 6, 1> wrenchOnLink(const SimTK::State& state, const std::string& link,
                                           const Eigen::Vector3d& p_L, bool in_link_frame) const;
  double potentialEnergy(const SimTK::State& state) const;

  // Used by the force element.
  struct Resolved {
    int body;
    Eigen::Vector3d station;  ///< in the body frame
    std::string link;
  };
  const std::vector<ContactSurface>& surfaces() const { return surfaces_; }
  const std::vector<Resolved>& stations() const { return stations_; }
  /// The force on one station (base frame) and the stored energy, at a state realized to Velocity.
  Eigen::Vector3d stationForce(const SimTK::State& state, const Resolved& s, double* energy) const;

 private:
  ContactModel() = default;
  std::vector<ContactSurface> surfaces_;
  std::vector<ContactPoints> points_;
  std::vector<Resolved> stations_;
  const SimTK::SimbodyMatterSubsystem* matter_ = nullptr;
  std::vector<std::pair<std::string, LinkFrame>> links_;
};

/// A six-axis force/torque sensor on a link: the contact wrench about a point of the link, in
/// the link frame or the base frame, plus optional white noise (seeded) and a first-order
/// low-pass filter, y_k = y_{k-1} + a (x_k - y_{k-1}), a = dt / (dt + 1 / (2 pi f_c)).
struct ForceSensorSpec {
  std::string link;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  bool in_link_frame = true;
  double force_noise = 0.0;    ///< standard deviation, N
  double torque_noise = 0.0;   ///< standard deviation, N m
  double cutoff_hz = 0.0;      ///< 0: no filter
  unsigned seed = 1;
};

class ForceSensor {
 public:
  ForceSensor(std::shared_ptr<const ContactModel> contact, ForceSensorSpec spec);
  /// The reading at `state`, `dt` seconds after the previous one (the filter's step).
  Eigen::VectorXd read(const SimTK::State& state, double dt);
  const ForceSensorSpec& spec() const { return spec_; }

 private:
  std::shared_ptr<const ContactModel> contact_;
  ForceSensorSpec spec_;
  std::mt19937 rng_;
  Eigen::VectorXd filtered_;
};

}  // namespace opspace
