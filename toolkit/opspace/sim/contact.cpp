#include <opspace/sim/contact.hpp>
#include <opspace/errors.hpp>

#include <Simbody.h>

#include <Eigen/Geometry>
#include <cmath>
#include <stdexcept>

#include <opspace/model/detail/simbody_eigen.hpp>

namespace opspace {
namespace {

class ContactForceElement final : public SimTK::Force::Custom::Implementation {
 public:
  ContactForceElement(std::shared_ptr<const ContactModel> model, const SimTK::SimbodyMatterSubsystem& matter)
      : model_(std::move(model)), matter_(matter) {}

  void calcForce(const SimTK::State& state, SimTK::Vector_<SimTK::SpatialVec>& body_forces,
                 SimTK::Vector_<SimTK::Vec3>&, SimTK::Vector&) const override {
    for (const auto& s : model_->stations()) {
      const Eigen::Vector3d f = model_->stationForce(state, s, nullptr);
      if (f.isZero(0.0)) continue;
      matter_.getMobilizedBody(SimTK::MobilizedBodyIndex(s.body))
          .applyForceToBodyPoint(state, toSimTK(s.station), toSimTK(f), body_forces);
    }
  }
  SimTK::Real calcPotentialEnergy(const SimTK::State& state) const override { return model_->potentialEnergy(state); }

 private:
  std::shared_ptr<const ContactModel> model_;
  const SimTK::SimbodyMatterSubsystem& matter_;
};

}  // namespace

std::shared_ptr<ContactModel> ContactModel::create(std::vector<ContactSurface> surfaces, std::vector<ContactPoints> points) {
  for (auto& s : surfaces) {
    const std::string what = "contact surface '" + s.name + "': ";
    if (s.shape == ContactSurface::Shape::Plane && std::abs(s.normal.norm() - 1.0) > 1e-9) {
      if (s.normal.norm() == 0) throw BadInput(what + "the normal is the zero vector");
      s.normal.normalize();
    }
    if (s.shape == ContactSurface::Shape::Sphere && !(s.radius > 0)) throw BadInput(what + "radius must be positive");
    if (!(s.stiffness >= 0) || !(s.damping >= 0) || !(s.friction >= 0) || !(s.tangential_damping >= 0))
      throw BadInput(what + "stiffness, damping, friction and tangential damping must be >= 0");
  }
  if (surfaces.empty()) throw BadInput("contact: no surfaces");
  if (points.empty()) throw BadInput("contact: no contact points");
  for (const auto& p : points)
    if (p.points.empty()) throw BadInput("contact: link '" + p.link + "' has no contact points");
  std::shared_ptr<ContactModel> m(new ContactModel());
  m->surfaces_ = std::move(surfaces);
  m->points_ = std::move(points);
  return m;
}

std::function<void(const ModelBuild&)> ContactModel::extension() {
  std::shared_ptr<ContactModel> self = shared_from_this();
  return [self](const ModelBuild& build) {
    self->stations_.clear();
    self->links_.clear();
    for (const auto& cp : self->points_) {
      LinkFrame lf;
      try {
        lf = build.link(cp.link);
      } catch (const std::invalid_argument& e) {
        throw BadInput(std::string("contact points: ") + e.what());
      }
      self->links_.emplace_back(cp.link, lf);
      for (const auto& p : cp.points) self->stations_.push_back({lf.body, lf.p_BL + lf.R_BL * p, cp.link});
    }
    self->matter_ = &build.matter;
    SimTK::Force::Custom(build.forces, new ContactForceElement(self, build.matter));
  };
}

Eigen::Vector3d ContactModel::stationForce(const SimTK::State& state, const Resolved& s, double* energy) const {
  const auto& body = matter_->getMobilizedBody(SimTK::MobilizedBodyIndex(s.body));
  const Eigen::Vector3d p = toEigen(body.findStationLocationInGround(state, toSimTK(s.station)));
  const Eigen::Vector3d v = toEigen(body.findStationVelocityInGround(state, toSimTK(s.station)));
  Eigen::Vector3d f = Eigen::Vector3d::Zero();
  for (const auto& surf : surfaces_) {
    double delta;
    Eigen::Vector3d n;
    if (surf.shape == ContactSurface::Shape::Plane) {
      n = surf.normal;
      delta = surf.offset - n.dot(p);
    } else {
      const Eigen::Vector3d r = p - surf.center;
      const double d = r.norm();
      if (d == 0) continue;  // at the centre the normal is undefined; the point is deep inside
      n = r / d;
      delta = surf.radius - d;
    }
    if (delta <= 0) continue;
    const double delta_dot = -n.dot(v);
    const double fn = std::max(0.0, surf.stiffness * delta + surf.damping * delta_dot);
    f += fn * n;
    if (surf.friction > 0 && surf.tangential_damping > 0) {
      const Eigen::Vector3d vt = v - n.dot(v) * n;
      const double speed = vt.norm();
      if (speed > 0) f -= std::min(surf.tangential_damping * speed, surf.friction * fn) * (vt / speed);
    }
    if (energy) *energy += 0.5 * surf.stiffness * delta * delta;
  }
  return f;
}

double ContactModel::potentialEnergy(const SimTK::State& state) const {
  double e = 0;
  for (const auto& s : stations_) stationForce(state, s, &e);
  return e;
}

Eigen::Matrix<double, 6, 1> ContactModel::wrenchOnLink(const SimTK::State& state, const std::string& link,
                                                        const Eigen::Vector3d& p_L, bool in_link_frame) const {
  const LinkFrame* lf = nullptr;
  for (const auto& [name, frame] : links_)
    if (name == link) lf = &frame;
  if (!lf) throw BadInput("force sensor: link '" + link + "' carries no contact points");
  const auto& body = matter_->getMobilizedBody(SimTK::MobilizedBodyIndex(lf->body));
  const SimTK::Transform& X_GB = body.getBodyTransform(state);
  const Eigen::Matrix3d R_GB = toEigen(X_GB.R());
  const Eigen::Vector3d p_GB = toEigen(X_GB.p());
  const Eigen::Vector3d sensor = p_GB + R_GB * (lf->p_BL + lf->R_BL * p_L);
  Eigen::Vector3d f = Eigen::Vector3d::Zero(), m = Eigen::Vector3d::Zero();
  for (const auto& s : stations_) {
    if (s.link != link) continue;
    const Eigen::Vector3d fi = stationForce(state, s, nullptr);
    f += fi;
    m += (p_GB + R_GB * s.station - sensor).cross(fi);
  }
  Eigen::Matrix<double, 6, 1> w;
  if (in_link_frame) {
    const Eigen::Matrix3d R_GL = R_GB * lf->R_BL;
    w << R_GL.transpose() * f, R_GL.transpose() * m;
  } else {
    w << f, m;
  }
  return w;
}

ForceSensor::ForceSensor(std::shared_ptr<const ContactModel> contact, ForceSensorSpec spec)
    : contact_(std::move(contact)), spec_(std::move(spec)), rng_(spec_.seed) {
  if (!(spec_.force_noise >= 0) || !(spec_.torque_noise >= 0) || !(spec_.cutoff_hz >= 0))
    throw BadInput("force sensor: noise and cutoff must be >= 0");
}

Eigen::VectorXd ForceSensor::read(const SimTK::State& state, double dt) {
  Eigen::VectorXd x = contact_->wrenchOnLink(state, spec_.link, spec_.point, spec_.in_link_frame);
  std::normal_distribution<double> unit(0.0, 1.0);
  for (int i = 0; i < 6; ++i) {
    const double sd = i < 3 ? spec_.force_noise : spec_.torque_noise;
    if (sd > 0) x(i) += sd * unit(rng_);
  }
  if (spec_.cutoff_hz > 0 && filtered_.size() == 6 && dt > 0) {
    const double a = dt / (dt + 1.0 / (2.0 * M_PI * spec_.cutoff_hz));
    filtered_ += a * (x - filtered_);
  } else {
    filtered_ = x;
  }
  return filtered_;
}

}  // namespace opspace
