// The viewer's scenes (scene.hpp): links and their shapes, frames with ellipsoids, the camera.

#include <opspace/studies/view/scene.hpp>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include <opspace/analysis/inertia_ellipsoid.hpp>
#include <opspace/compute.hpp>
#include <opspace/data.hpp>
#include <opspace/dynamics/numeric_singularities.hpp>
#include <opspace/dynamics/task_coordinates.hpp>
#include <opspace/errors.hpp>
#include <opspace/model.hpp>
#include <opspace/systems/shipped_singularities.hpp>

namespace opspace::studies {
namespace fs = std::filesystem;
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::string base64(const std::string& bytes) {
  static const char* const abc = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const unsigned v = (static_cast<unsigned char>(bytes[i]) << 16) | (static_cast<unsigned char>(bytes[i + 1]) << 8) |
                       static_cast<unsigned char>(bytes[i + 2]);
    for (int k = 3; k >= 0; --k) out += abc[(v >> (6 * k)) & 63];
  }
  if (i < bytes.size()) {
    unsigned v = static_cast<unsigned char>(bytes[i]) << 16;
    if (i + 1 < bytes.size()) v |= static_cast<unsigned char>(bytes[i + 1]) << 8;
    out += abc[(v >> 18) & 63];
    out += abc[(v >> 12) & 63];
    out += i + 1 < bytes.size() ? abc[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

nlohmann::json vec(const Eigen::Vector3d& v) { return {v(0), v(1), v(2)}; }

/// [R row-major (9), p (3)], as the player reads a pose.
nlohmann::json pose(const Eigen::Matrix3d& R, const Eigen::Vector3d& p) {
  nlohmann::json j = nlohmann::json::array();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) j.push_back(R(r, c));
  for (int k = 0; k < 3; ++k) j.push_back(p(k));
  return j;
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

/// The largest of 1, 2 and 5 times a power of ten that is at most x (> 0).
double niceFloor(double x) {
  const double e = std::pow(10.0, std::floor(std::log10(x)));
  for (double f : {5.0, 2.0, 1.0})
    if (f * e <= x) return f * e;
  return e;
}

std::string fmt(double v, int digits = 3) {
  std::ostringstream os;
  os.precision(digits);
  os << v;
  return os.str();
}

bool samePoints(const std::vector<OperationalPoint>& a, const std::vector<OperationalPoint>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (a[i].link != b[i].link || a[i].p_L != b[i].p_L || a[i].R_BT != b[i].R_BT || a[i].task.rows != b[i].task.rows)
      return false;
  return true;
}

}  // namespace

void validate(const SceneOptions& o) {
  if (!(o.translational_scale >= 0) || !std::isfinite(o.translational_scale))
    throw BadInput("--ellipsoid-scale: must be a finite number >= 0 (0: chosen), got " + fmt(o.translational_scale));
  if (!(o.rotational_scale >= 0) || !std::isfinite(o.rotational_scale))
    throw BadInput("--rotational-scale: must be a finite number >= 0 (0: chosen), got " + fmt(o.rotational_scale));
  if (!(o.eta > 0) || !std::isfinite(o.eta)) throw BadInput("--eta: must be a positive finite number, got " + fmt(o.eta));
  if (o.width < 64 || o.width > 8192 || o.height < 64 || o.height > 8192)
    throw BadInput("--size: width and height must be in [64, 8192] pixels, got " + std::to_string(o.width) + "x" +
                   std::to_string(o.height));
  for (const std::string& p : o.package_paths)
    if (p.empty() || p.back() == '=' || p.front() == '=')
      throw BadInput("--package-path: expected NAME=DIR or DIR, got '" + p + "'");
}

SceneEllipsoid ellipsoidFromInverse(const Eigen::Matrix3d& B, const Eigen::Vector3d& centre, const std::string& kind) {
  if (!B.allFinite() || !centre.allFinite()) throw BadInput("ellipsoid: the inverse inertia block or its centre is not finite");
  const double norm = B.cwiseAbs().maxCoeff();
  if ((B - B.transpose()).cwiseAbs().maxCoeff() > 1e-9 * std::max(norm, 1e-300))
    throw BadInput("ellipsoid: the inverse inertia block is not symmetric");
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(0.5 * (B + B.transpose()));
  const Eigen::Vector3d mu = es.eigenvalues();  // ascending: the largest mass first
  SceneEllipsoid e;
  e.kind = kind;
  e.centre = centre;
  const double mu_max = std::max(mu.cwiseAbs().maxCoeff(), 1e-300);
  for (int k = 0; k < 3; ++k) {
    e.values(k) = mu(k) <= 1e-12 * mu_max ? kInf : 1.0 / mu(k);
    Eigen::Vector3d d = es.eigenvectors().col(k);
    Eigen::Index big = 0;
    d.cwiseAbs().maxCoeff(&big);
    if (d(big) < 0) d = -d;
    e.axes.col(k) = d;
  }
  return e;
}

SceneEllipsoid forceEllipsoid(const Eigen::MatrixXd& inverse, const TaskSelection& task, const Eigen::Matrix3d& R_BT,
                              const Eigen::Vector3d& centre, const std::string& kind) {
  std::vector<int> axes;
  const std::vector<int> rows = forceRows(task, &axes);
  if (rows.empty()) throw BadInput("ellipsoid: the task " + task.describe() + " has no force rows");
  if (inverse.rows() != task.size() || inverse.cols() != task.size())
    throw BadInput("ellipsoid: the inverse inertia is " + std::to_string(inverse.rows()) + " x " + std::to_string(inverse.cols()) +
                   "; the task has " + std::to_string(task.size()) + " rows");
  Eigen::Matrix3d B = Eigen::Matrix3d::Zero();  // in the task frame's axes; an absent axis: a zero row and column
  for (std::size_t a = 0; a < rows.size(); ++a)
    for (std::size_t b = 0; b < rows.size(); ++b) B(axes[a], axes[b]) = inverse(rows[a], rows[b]);
  SceneEllipsoid e = ellipsoidFromInverse(0.5 * (B + B.transpose()), centre, kind);
  if (rows.size() < 3) {  // a planar task: an axis outside the force rows carries no mass (drawn flat), last
    auto missing = [&](int k) {
      for (int r : axes)
        if (std::abs(e.axes(r, k)) > 1e-9) return false;
      return true;
    };
    SceneEllipsoid sorted = e;
    int out = 0;
    for (int pass = 0; pass < 2; ++pass)
      for (int k = 0; k < 3; ++k)
        if ((pass == 1) == missing(k)) {
          sorted.values(out) = pass == 1 ? 0.0 : e.values(k);
          sorted.axes.col(out++) = e.axes.col(k);
        }
    e = sorted;
  }
  e.axes = R_BT * e.axes;  // the task frame's axes into the base frame
  return e;
}

struct RobotScene::Impl {
  std::shared_ptr<const RobotModel> robot;
  SceneOptions options;
  std::vector<std::string> names, notices, keys;
  nlohmann::json links = nlohmann::json::array();
  double reach = 1.0;  ///< the robot's size: the sum of its joint offsets (m)
  struct Frame {
    nlohmann::json head;                    ///< t, label, poses, banner
    nlohmann::json overlays = nlohmann::json::array();
    std::vector<SceneEllipsoid> ellipsoids;
    std::vector<Eigen::Vector3d> seen;      ///< points the camera must see
    std::vector<Eigen::Vector3d> origins;   ///< the link origins (the view's direction follows them)
  };
  std::vector<Frame> frames;
  nlohmann::json statics = nlohmann::json::array();
  nlohmann::json plots = nlohmann::json::array();
  std::size_t mesh_bytes = 0;
  // The operational-space model of the last point list asked for, and its singularity factors.
  std::vector<OperationalPoint> points;
  std::unique_ptr<Model> model;
  std::unique_ptr<Data> data;
  std::vector<std::shared_ptr<const SingularityModel>> singularities;

  std::optional<fs::path> resolveMesh(const std::string& name) const;
  void buildLinks();
  Frame& frame(int i) {
    if (i < 0 || i >= static_cast<int>(frames.size())) throw BadInput("scene: no frame " + std::to_string(i));
    return frames[static_cast<std::size_t>(i)];
  }
};

std::optional<fs::path> RobotScene::Impl::resolveMesh(const std::string& name) const {
  std::error_code ec;
  auto exists = [&ec](const fs::path& p) { return fs::is_regular_file(p, ec); };
  const std::string pkg = "package://", file = "file://";
  if (name.rfind(pkg, 0) == 0) {
    const std::string rest = name.substr(pkg.size());
    const std::size_t slash = rest.find('/');
    if (slash == std::string::npos) return std::nullopt;
    const std::string package = rest.substr(0, slash), inside = rest.substr(slash + 1);
    for (const std::string& entry : options.package_paths) {
      const std::size_t eq = entry.find('=');
      if (eq != std::string::npos) {
        if (entry.substr(0, eq) == package && exists(fs::path(entry.substr(eq + 1)) / inside))
          return fs::path(entry.substr(eq + 1)) / inside;
        continue;
      }
      const fs::path dir(entry);
      if (exists(dir / package / inside)) return dir / package / inside;
      if (dir.filename() == package && exists(dir / inside)) return dir / inside;
      if (dir.filename().empty() && dir.parent_path().filename() == package && exists(dir / inside)) return dir / inside;
    }
    return std::nullopt;
  }
  fs::path p = name.rfind(file, 0) == 0 ? fs::path(name.substr(file.size())) : fs::path(name);
  if (p.is_relative()) {
    const fs::path source(robot->source());
    if (!exists(source)) return std::nullopt;
    p = source.parent_path() / p;
  }
  if (exists(p)) return p;
  return std::nullopt;
}

void RobotScene::Impl::buildLinks() {
  names = robot->linkNames();
  const std::vector<JointInfo>& joints = robot->joints();
  const std::vector<Eigen::Vector3d> origins = robot->jointOrigins();
  reach = 0;
  for (const auto& o : origins) reach += o.norm();
  reach = std::max(reach, 0.2);
  const double radius = std::clamp(0.03 * reach, 0.006, 0.05);
  std::map<std::string, nlohmann::json> shapes;
  std::map<std::string, bool> fallback;
  for (const std::string& n : names) shapes[n] = nlohmann::json::array();
  for (const LinkVisual& v : robot->visuals()) {
    nlohmann::json s;
    switch (v.shape) {
      case LinkVisual::Shape::Box: s = {{"type", "box"}, {"size", vec(v.size)}}; break;
      case LinkVisual::Shape::Cylinder: s = {{"type", "cylinder"}, {"size", {v.size(0), v.size(1)}}}; break;
      case LinkVisual::Shape::Sphere: s = {{"type", "sphere"}, {"size", {v.size(0)}}}; break;
      case LinkVisual::Shape::Mesh: {
        const std::optional<fs::path> path = resolveMesh(v.mesh);
        const std::string ext = path ? lower(path->extension().string()) : std::string();
        std::string why;
        if (!path)
          why = "not found" + std::string(v.mesh.rfind("package://", 0) == 0
                                              ? (options.package_paths.empty() ? " (give --package-path to resolve package:// names)"
                                                                               : " on the package paths")
                                              : "");
        else if (ext != ".stl" && ext != ".dae")
          why = "format '" + ext + "' is not drawn (STL and COLLADA are)";
        std::string bytes;
        std::error_code size_error;
        const auto size = why.empty() ? fs::file_size(*path, size_error) : 0;
        if (why.empty() && !size_error && mesh_bytes + size > options.max_mesh_bytes)
          why = "would take the scene's meshes past " + std::to_string(options.max_mesh_bytes >> 20) + " MiB";
        if (why.empty()) {
          std::ifstream in(*path, std::ios::binary);
          std::ostringstream ss;
          ss << in.rdbuf();
          bytes = ss.str();
          if (!in || bytes.empty()) why = "cannot be read (" + path->string() + ")";
          else if (mesh_bytes + bytes.size() > options.max_mesh_bytes)
            why = "would take the scene's meshes past " + std::to_string(options.max_mesh_bytes >> 20) + " MiB";
        }
        if (!why.empty()) {
          notices.push_back("link '" + v.link + "': mesh '" + v.mesh + "' " + why + "; drawn as capsules between its joint frames");
          fallback[v.link] = true;
          continue;
        }
        mesh_bytes += bytes.size();
        s = {{"type", "mesh"}, {"format", ext.substr(1)}, {"scale", vec(v.scale)}, {"data", base64(bytes)}};
        break;
      }
    }
    s["pose"] = pose(v.R_LV, v.p_LV);
    if (v.rgba && (v.rgba->head<3>().array() > 0).any())
      s["colour"] = {(*v.rgba)(0), (*v.rgba)(1), (*v.rgba)(2)};
    shapes[v.link].push_back(std::move(s));
  }
  // The root: the link no joint moves. A root that is only a frame (a "world" joining arms,
  // no mass and no geometry) gets no capsules to the bases it holds.
  std::map<std::string, bool> is_child;
  for (const JointInfo& j : joints) is_child[j.child_link] = true;
  for (const std::string& n : names) {
    nlohmann::json& s = shapes[n];
    if (!s.empty() && !fallback[n]) continue;
    const bool bare_root = !is_child[n] && s.empty();
    bool any = false;  // capsules from the link frame to each child joint's frame
    for (std::size_t j = 0; j < joints.size(); ++j)
      if (joints[j].parent_link == n) {
        // A floating or planar joint's origin is no part of a link; nor a bare root's welds.
        if (joints[j].type == JointType::Floating || joints[j].type == JointType::Planar) continue;
        if (bare_root && joints[j].type == JointType::Fixed) continue;
        s.push_back({{"type", "capsule"}, {"from", {0, 0, 0}}, {"to", vec(origins[j])}, {"radius", radius}});
        any = true;
      }
    if (!any && !bare_root) s.push_back({{"type", "sphere"}, {"size", {radius * 1.2}}, {"pose", pose(Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero())}});
  }
  for (const std::string& n : names) links.push_back({{"name", n}, {"shapes", shapes[n]}});
}

RobotScene::RobotScene(std::shared_ptr<const RobotModel> robot, SceneOptions options) : impl_(std::make_unique<Impl>()) {
  if (!robot) throw BadInput("scene: no robot");
  validate(options);
  impl_->robot = std::move(robot);
  impl_->options = std::move(options);
  impl_->buildLinks();
}
RobotScene::~RobotScene() = default;
RobotScene::RobotScene(RobotScene&&) noexcept = default;

const RobotModel& RobotScene::robot() const { return *impl_->robot; }
const std::vector<std::string>& RobotScene::notices() const { return impl_->notices; }
int RobotScene::frameCount() const { return static_cast<int>(impl_->frames.size()); }

int RobotScene::addPoses(const Eigen::VectorXd& q, std::optional<double> t, const std::string& label) {
  Impl& I = *impl_;
  const auto poses = I.robot->linkPoses(q);
  Impl::Frame f;
  f.head["poses"] = nlohmann::json::array();
  for (const auto& [R, p] : poses) {
    f.head["poses"].push_back(pose(R, p));
    f.seen.push_back(p);
    f.origins.push_back(p);
  }
  if (t) f.head["t"] = *t;
  if (!label.empty()) f.head["label"] = label;
  I.frames.push_back(std::move(f));
  return static_cast<int>(I.frames.size()) - 1;
}

int RobotScene::addConfiguration(const Eigen::VectorXd& q, const std::vector<OperationalPoint>& points,
                                 std::optional<double> t, const std::string& label) {
  Impl& I = *impl_;
  const int index = addPoses(q, t, label);
  if (points.empty()) return index;
  if (!I.model || !samePoints(points, I.points)) {
    I.points = points;
    I.model = std::make_unique<Model>(I.robot, points);
    I.data = std::make_unique<Data>(*I.model);
    I.singularities.clear();
    for (const OperationalPoint& p : points) {
      try {
        I.singularities.push_back(findSingularities(*I.robot, p));
      } catch (const std::exception& e) {
        I.singularities.push_back(nullptr);
        I.notices.push_back("point on '" + p.link + "': no singularity factors (" + e.what() + "); D_s is not marked");
      }
    }
  }
  compute(*I.model, *I.data, I.robot->normalizedQ(q), Eigen::VectorXd::Zero(I.robot->nv()));
  for (std::size_t i = 0; i < points.size(); ++i) {
    const OperationalPoint& pt = points[i];
    const OperationalSpaceModel& osm = I.data->result(static_cast<int>(i));
    const Eigen::Vector3d x = osm.task.p_BP;
    addMarker(index, x, 0.012 * I.reach, "#e07010");
    std::optional<SceneEllipsoid> trans;
    if (!forceRows(pt.task).empty()) {
      SceneEllipsoid e = forceEllipsoid(osm.Lambda_inv, pt.task, pt.R_BT, x);
      e.label = "translational";
      trans = e;
      addEllipsoid(index, e);
    }
    const int rb = rotationBlock(pt.task);
    if (I.options.rotational && rb >= 0) {
      SceneEllipsoid e = ellipsoidFromInverse(osm.Lambda_inv.block<3, 3>(rb, rb), x, "rotational");
      e.axes = pt.R_BT * e.axes;
      e.label = "rotational";
      e.colour = "#e08a1a";
      addEllipsoid(index, e);
    }
    // The neighbourhoods D_s (eq. 28) and the singular direction.
    std::string inside;
    if (I.singularities[i]) {
      const SingularityFactors f = I.singularities[i]->evaluate(I.robot->normalizedQ(q), I.options.eta);
      for (const SingularityFactor& s : f.factors)
        if (s.inside()) inside += (inside.empty() ? "" : ", ") + s.name + " (s = " + fmt(s.value) + ")";
    }
    const bool singular_mass = trans && std::isinf(trans->values(0));
    if (!inside.empty() || singular_mass) {
      I.frame(index).overlays.push_back({{"type", "ring"}, {"at", vec(x)}, {"radius", 0.06 * I.reach}, {"colour", "#d02020"}});
      std::string banner = "point on '" + pt.link + "': ";
      banner += inside.empty() ? "singular" : "inside D_s (eta = " + fmt(I.options.eta) + "): " + inside;
      if (trans) {
        const Eigen::Vector3d u = trans->axes.col(0);
        const double len = 0.35 * I.reach;
        addArrow(index, x - 0.5 * len * u, len * u, "#d02020", "singular direction");
        banner += "; singular direction [" + fmt(u(0)) + ", " + fmt(u(1)) + ", " + fmt(u(2)) + "]";
        if (!singular_mass) banner += " (the largest mass, " + fmt(trans->values(0)) + " kg)";
      }
      const std::string before = I.frame(index).head.value("banner", "");
      setBanner(index, before.empty() ? banner : before + "; " + banner);
    }
  }
  return index;
}

void RobotScene::addEllipsoid(int frame, const SceneEllipsoid& e) {
  Impl::Frame& f = impl_->frame(frame);
  f.ellipsoids.push_back(e);
  f.seen.push_back(e.centre);
}
void RobotScene::addArrow(int frame, const Eigen::Vector3d& from, const Eigen::Vector3d& v, const std::string& colour,
                          const std::string& label) {
  Impl::Frame& f = impl_->frame(frame);
  f.overlays.push_back({{"type", "arrow"}, {"from", vec(from)}, {"vector", vec(v)}, {"colour", colour}, {"label", label},
                        {"head", 0.04 * impl_->reach}});
  f.seen.push_back(from);
  f.seen.push_back(from + v);
}
void RobotScene::addMarker(int frame, const Eigen::Vector3d& at, double radius, const std::string& colour) {
  impl_->frame(frame).overlays.push_back({{"type", "sphere"}, {"at", vec(at)}, {"radius", radius}, {"colour", colour}});
}
void RobotScene::addTriad(int frame, const Eigen::Matrix3d& R, const Eigen::Vector3d& p, double size) {
  impl_->frame(frame).overlays.push_back({{"type", "triad"}, {"pose", pose(R, p)}, {"size", size}});
}
void RobotScene::setBanner(int frame, const std::string& text) { impl_->frame(frame).head["banner"] = text; }
void RobotScene::addStaticBox(const Eigen::Matrix3d& R, const Eigen::Vector3d& p, const Eigen::Vector3d& size,
                              const std::string& colour, double opacity) {
  impl_->statics.push_back({{"type", "box"}, {"pose", pose(R, p)}, {"size", vec(size)}, {"colour", colour}, {"opacity", opacity}});
}
void RobotScene::addKey(const std::string& text) { impl_->keys.push_back(text); }
void RobotScene::addNotice(const std::string& text) { impl_->notices.push_back(text); }
void RobotScene::addPlot(const std::string& title, const std::string& unit, const std::vector<double>& t,
                         const std::vector<std::pair<std::string, std::vector<double>>>& series) {
  nlohmann::json s = nlohmann::json::array();
  for (const auto& [name, values] : series) {
    if (values.size() != t.size()) throw BadInput("scene: plot '" + title + "': series '" + name + "' has the wrong length");
    nlohmann::json v = nlohmann::json::array();
    for (double x : values) v.push_back(std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr));
    s.push_back({{"name", name}, {"values", v}});
  }
  impl_->plots.push_back({{"title", title}, {"unit", unit}, {"t", t}, {"series", s}});
}

std::string RobotScene::json(const std::string& title, const std::string& subtitle, const std::string& name) const {
  const Impl& I = *impl_;
  if (I.frames.empty()) throw BadInput("scene: no frame to show");
  // One scale per kind: the options', or chosen so that the typical ellipsoid (the 70th
  // percentile of each ellipsoid's largest finite mass over every frame, as the 2-D figures do)
  // has its largest semi-axis at a quarter of the robot's size, rounded down to 1-2-5. A
  // semi-axis longer than half the robot's size (a mass near a singularity) is drawn at that
  // length, dashed, as an infinite one is.
  std::map<std::string, std::vector<double>> largest;
  for (const auto& f : I.frames)
    for (const auto& e : f.ellipsoids) {
      double m = 0;
      for (int k = 0; k < 3; ++k)
        if (std::isfinite(e.values(k))) m = std::max(m, e.values(k));
      largest[e.kind].push_back(m);
    }
  std::map<std::string, double> scale;
  for (auto& [kind, ms] : largest) {
    double s = kind == "rotational" ? I.options.rotational_scale : I.options.translational_scale;
    if (!(s > 0)) {
      auto at = ms.begin() + static_cast<std::ptrdiff_t>(0.7 * static_cast<double>(ms.size() - 1));
      std::nth_element(ms.begin(), at, ms.end());
      s = *at > 0 ? niceFloor(0.25 * I.reach / std::sqrt(*at)) : 1.0;
    }
    scale[kind] = s;
  }
  const double cap = 0.5 * I.reach;
  nlohmann::json frames = nlohmann::json::array();
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(kInf), hi = -lo;
  auto see = [&](const Eigen::Vector3d& p) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  };
  std::map<std::string, double> capped;  // the drawn length of an infinite axis, per kind
  Eigen::Vector3d links_lo = Eigen::Vector3d::Constant(kInf), links_hi = -links_lo;
  for (const auto& f : I.frames)
    for (const auto& p : f.origins) {
      links_lo = links_lo.cwiseMin(p);
      links_hi = links_hi.cwiseMax(p);
    }
  for (const auto& f : I.frames) {
    nlohmann::json j = f.head;
    j["overlays"] = f.overlays;
    for (const auto& p : f.seen) see(p);
    for (const auto& e : f.ellipsoids) {
      const double s = scale.at(e.kind);
      nlohmann::json semi = nlohmann::json::array(), values = nlohmann::json::array(), inf = nlohmann::json::array(),
                     axes = nlohmann::json::array(), capped_axes = nlohmann::json::array();
      for (int k = 0; k < 3; ++k) {
        const double m = e.values(k);
        const double drawn = s * std::sqrt(std::max(m, 0.0));
        const bool over = std::isinf(m) || drawn > cap;
        const double r = over ? cap : std::max(drawn, 0.002 * I.reach);
        if (over) capped[e.kind] = cap;
        semi.push_back(r);
        values.push_back(std::isinf(m) ? nlohmann::json("inf") : nlohmann::json(m));
        inf.push_back(std::isinf(m));
        capped_axes.push_back(over);
        axes.push_back(vec(e.axes.col(k)));
        if (!over) {  // the camera frames the robot and the finite ellipsoids, not the capped axes
          see(e.centre + r * e.axes.col(k));
          see(e.centre - r * e.axes.col(k));
        }
      }
      j["overlays"].push_back({{"type", "ellipsoid"}, {"kind", e.kind}, {"label", e.label}, {"centre", vec(e.centre)},
                               {"axes", axes}, {"semi", semi}, {"values", values}, {"infinite", inf}, {"capped", capped_axes}, {"colour", e.colour}, {"opacity", e.opacity},
                               {"scale", s}});
    }
    frames.push_back(std::move(j));
  }
  std::map<std::string, std::set<std::string>> colours;  // per kind: one colour is named in the key
  for (const auto& f : I.frames)
    for (const auto& e : f.ellipsoids) colours[e.kind].insert(e.colour);
  nlohmann::json keys = nlohmann::json::array();
  for (const auto& [kind, s] : scale) {
    const bool rot = kind == "rotational";
    const std::string unit = rot ? "kg m^2" : "kg";
    // A round value whose semi-axis is about a tenth of the robot's size.
    const double ref = niceFloor(std::pow(0.1 * I.reach / s, 2));
    const bool one = colours[kind].size() == 1;
    std::string text = kind + (one ? " ellipsoid" : " ellipsoids") + (one && rot ? " (orange)" : one && kind == "translational" ? " (blue)" : "") +
                       ": semi-axis s sqrt(m), s = " + fmt(s) + " m/sqrt(" + unit + "); " + fmt(s * std::sqrt(ref)) +
                       " m is " + fmt(ref) + " " + unit;
    if (capped.count(kind)) text += "; a semi-axis beyond " + fmt(capped[kind]) + " m (an infinite or near-singular mass) is drawn that long, its axis dashed red";
    keys.push_back({{"kind", kind}, {"scale", s}, {"reference", ref}, {"text", text}});
  }
  for (const std::string& k : I.keys) keys.push_back({{"text", k}});
  // The camera: from the front right, above, at a distance that holds the bounding sphere.
  const Eigen::Vector3d centre = 0.5 * (lo + hi);
  const double radius = std::max(0.5 * (hi - lo).norm(), 0.1);
  const double fov = 40.0;
  const Eigen::Vector3d extent = links_hi - links_lo;
  const bool flat = extent.z() < 0.08 * extent.head<2>().maxCoeff();  // a planar robot: look from above
  // Looking across the longer horizontal extent, so that side-by-side arms do not hide each other.
  const Eigen::Vector3d side = extent.y() > extent.x() ? Eigen::Vector3d(1.5, -0.55, 0.75) : Eigen::Vector3d(0.55, -1.5, 0.75);
  const Eigen::Vector3d dir = (flat ? Eigen::Vector3d(0.25, -0.5, 1.0) : side).normalized();
  const double aspect = static_cast<double>(I.options.width) / I.options.height;
  const double half = fov * M_PI / 360.0;
  const double fit = std::min(std::tan(half), std::tan(half) * aspect);
  const double distance = 1.2 * radius / std::sin(std::atan(fit));
  nlohmann::json scene;
  scene["format"] = "opspace-scene";
  scene["version"] = 1;
  scene["title"] = title;
  if (!subtitle.empty()) scene["subtitle"] = subtitle;
  scene["name"] = name.empty() ? "opspace-view" : name;
  scene["width"] = I.options.width;
  scene["height"] = I.options.height;
  scene["units"] = "m";
  scene["links"] = I.links;
  scene["frames"] = std::move(frames);
  scene["static"] = I.statics;
  scene["keys"] = keys;
  scene["notices"] = I.notices;
  scene["plots"] = I.plots;
  scene["show_frames"] = I.options.joint_frames;
  scene["frame_size"] = 0.05 * I.reach;
  scene["grid_size"] = niceFloor(4 * std::max(radius, 0.25));
  scene["camera"] = {{"fov", fov},
                     {"near", distance / 100},
                     {"far", distance * 100},
                     {"up", {0, 0, 1}},
                     {"target", vec(centre)},
                     {"position", vec(centre + distance * dir)}};
  return scene.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

}  // namespace opspace::studies
