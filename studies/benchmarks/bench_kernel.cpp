// bench_kernel: the full 6-D operational-space update (A, b, g, J_o, Jdot_o qdot, Lambda,
// Jbar, N^T, mu, p) by every route, in one run, so that the figures are ratios (issue #10):
//
//   Kernel     OperationalSpaceKernel::update (toolkit/opspace/operational_space_kernel)
//   Simbody    realize(Velocity) + computeOperationalSpaceModel (the system of record)
//   MuJoCo     mj_kinematics, mj_comPos, mj_crb, mj_fullM, mj_jac, mj_comVel, mj_rne (twice:
//              with and without speeds, for b and g), mj_rnePostConstraint (for Jdot qdot),
//              then the kernel's algebra          [built when libmujoco-dev is found]
//   KDL        ChainDynParam (mass, Coriolis, gravity), ChainJntToJacSolver,
//              ChainJntToJacDotSolver, ChainFkSolverPos, then the kernel's algebra
//                                                  [built when liborocos-kdl + kdl_parser are found]
//
// on the shipped Panda (7) and PUMA 560 (6), and on seeded random chains with n = 3, 6, 7, 12
// (6-D task for n >= 6, position task for n = 3 ... 5, (x, y) for n = 2). Each route cycles through the same 64 seeded
// states. Besides the mean time per update, each benchmark reports
//   p50_ns, p99_ns   per-call latency over 5000 individually timed calls after the run,
//   allocs           heap allocations per update (this binary counts operator new),
//   max_diff         the largest difference of any output from the kernel's, relative to the
//                    output's size (peers and Simbody): the routes compute the same numbers.
// Also: the two-rate split (slow layer, servo step), the articulated-body route to Lambda^-1
// against the CRBA route, and the kernel at n = 2 ... 12 for the scaling table.
// studies/benchmarks/kernel_report.py turns the JSON output into the tables of docs/kernel.md.

#include <benchmark/benchmark.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include <Simbody.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <new>
#include <random>
#include <unistd.h>

#include <opspace/compute.hpp>
#include <opspace/model/random_chain.hpp>
#include <opspace/io/detail/allocation_counter.hpp>
#include <opspace/dynamics/detail/small_symmetric_eigenvalues.hpp>
#ifdef OPSPACE_HAVE_PINOCCHIO
#include "pinocchio_route.hpp"
#endif
#include <opspace/dynamics/operational_space_kernel.hpp>
#include <opspace/dynamics/operational_space_model.hpp>
#include <opspace/systems/shipped_robots.hpp>

#ifdef OPSPACE_HAVE_MUJOCO
#include <mujoco/mujoco.h>
#endif
#ifdef OPSPACE_HAVE_KDL
#include <kdl/chaindynparam.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacdotsolver.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <kdl_parser/kdl_parser.hpp>
#endif


namespace {

using opspace::KernelWorkspace;
using opspace::OperationalSpaceKernel;
// One bound for every case, the largest (#21: chains of 24 and 48 joints). BM_KernelBound16
// and BM_KernelSmall measure the same update with the 16- and 8-joint bounds (Data uses the 16
// bound up to 16 joints): the bound changes the storage, not the work.
constexpr int kMax = opspace::kKernelMaxDof;
using Workspace = KernelWorkspace<kMax>;

struct Case {
  std::string name, urdf_xml;
  opspace::RobotModel model;
  opspace::OperationalPoint point;
  std::vector<Eigen::VectorXd> q, qdot;
};

std::string readFile(const std::string& path) {
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// 64 seeded states within the joint limits where Lambda^-1 is well conditioned (cond < 1e6):
// the benchmark measures the regular update; near-singular states would make the routes'
// outputs incomparable (the kernel flags them, eq. 17 loses its digits).
Case makeCase(const std::string& name, const std::string& xml, const std::string& tip, int n) {
  Case c{name, xml, opspace::RobotModel::fromUrdfString(xml, name), {}, {}, {}};
  c.point.link = tip;
  c.point.task = n >= 6   ? opspace::TaskSelection::full()
                 : n >= 3 ? opspace::TaskSelection::position()
                          : opspace::TaskSelection::fromRows({0, 1});
  const OperationalSpaceKernel kernel = OperationalSpaceKernel::compile(c.model, c.point);
  auto ws = std::make_unique<Workspace>();
  kernel.prepare(*ws);
  std::mt19937 rng(20261213u + static_cast<unsigned>(n));
  const Eigen::VectorXd lo = c.model.lowerLimits(), hi = c.model.upperLimits();
  for (int attempt = 0; c.q.size() < 64; ++attempt) {
    if (attempt > 100000) throw std::runtime_error("bench_kernel: " + name + ": no well-conditioned states");
    Eigen::VectorXd q(c.model.nq()), qd(c.model.nv());
    for (int i = 0; i < c.model.nq(); ++i) {
      const double a = std::isfinite(lo(i)) ? lo(i) : -M_PI, b = std::isfinite(hi(i)) ? hi(i) : M_PI;
      q(i) = std::uniform_real_distribution<double>(a, b)(rng);
      qd(i) = std::uniform_real_distribution<double>(-1, 1)(rng);
    }
    kernel.update(q, qd, *ws);
    if (ws->singular) continue;
    const Eigen::VectorXd l = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(Eigen::MatrixXd(ws->Lambda_inv)).eigenvalues();
    if (!(l(0) > 1e-6 * l(l.size() - 1))) continue;
    c.q.push_back(q);
    c.qdot.push_back(qd);
  }
  return c;
}

const std::vector<Case>& cases() {
  static const std::vector<Case> all = [] {
    std::vector<Case> v;
    for (const std::string name : {"panda", "puma560"}) {
      const opspace::ShippedRobot r = opspace::findShippedRobot(name);
      v.push_back(makeCase(name, readFile(r.urdf_path), r.tip, name == "panda" ? 7 : 6));
    }
    for (int n = 2; n <= 12; ++n) {
      std::mt19937 rng(1000u + static_cast<unsigned>(n));
      v.push_back(makeCase("chain" + std::to_string(n), opspace::randomChainUrdf(n, rng), "tip", n));
    }
    // Any size (#21): long chains and branched trees (each joint hangs from a drawn earlier link
    // with chance 0.4; the point is on the last joint's link).
    for (int n : {24, 48}) {
      std::mt19937 rng(1000u + static_cast<unsigned>(n));
      v.push_back(makeCase("chain" + std::to_string(n), opspace::randomChainUrdf(n, rng), "tip", n));
      opspace::RandomChainOptions tree;
      tree.branch_chance = 0.4;
      std::mt19937 tree_rng(2000u + static_cast<unsigned>(n));
      v.push_back(makeCase("tree" + std::to_string(n), opspace::randomChainUrdf(n, tree_rng, tree), "tip", n));
    }
    return v;
  }();
  return all;
}
const Case& findCase(const std::string& name) {
  for (const Case& c : cases())
    if (c.name == name) return c;
  throw std::invalid_argument("no benchmark case " + name);
}

// |a - b| relative to the larger entry, or to `floor` where that is larger (N^T is a projector
// with entries of order 1 that vanishes for a square J: its round-off is measured against 1).
double relDiff(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, double floor = 1e-300) {
  const double scale = std::max({floor, a.cwiseAbs().maxCoeff(), b.cwiseAbs().maxCoeff()});
  return (a - b).cwiseAbs().maxCoeff() / scale;
}
// The largest relative difference of the outputs in `w` from the kernel's at the same state.
double diffFromKernel(const Workspace& w, const Workspace& k) {
  double d = 0;
  d = std::max(d, relDiff(w.A, k.A));
  d = std::max(d, relDiff(w.b, k.b));
  d = std::max(d, relDiff(w.g, k.g));
  d = std::max(d, relDiff(w.J, k.J));
  d = std::max(d, relDiff(w.Jdot_qdot, k.Jdot_qdot));
  d = std::max(d, relDiff(w.Lambda, k.Lambda));
  d = std::max(d, relDiff(w.Jbar, k.Jbar));
  d = std::max(d, relDiff(w.N_T, k.N_T, 1.0));
  d = std::max(d, relDiff(w.mu, k.mu));
  d = std::max(d, relDiff(w.p, k.p));
  return d;
}

// Runs `call(state index)` in the benchmark loop, then times 5000 calls one by one for the
// latency percentiles, and counts heap allocations per call.
template <typename F>
void measure(benchmark::State& st, size_t nstates, F&& call) {
  size_t i = 0;
  const long a0 = opspace::allocation_counter::count().load();
  long calls = 0;
  for (auto _ : st) {
    call(i);
    i = (i + 1) % nstates;
    ++calls;
  }
  st.counters["allocs"] = calls ? static_cast<double>(opspace::allocation_counter::count().load() - a0) / static_cast<double>(calls) : 0.0;
  std::vector<double> ns(5000);
  for (double& t : ns) {
    const auto t0 = std::chrono::steady_clock::now();
    call(i);
    const auto t1 = std::chrono::steady_clock::now();
    t = std::chrono::duration<double, std::nano>(t1 - t0).count();
    i = (i + 1) % nstates;
  }
  std::sort(ns.begin(), ns.end());
  st.counters["p50_ns"] = ns[ns.size() / 2];
  st.counters["p99_ns"] = ns[ns.size() * 99 / 100];
}

void BM_Kernel(benchmark::State& st, const std::string& name) {
  const Case& c = findCase(name);
  const OperationalSpaceKernel kernel = OperationalSpaceKernel::compile(c.model, c.point);
  auto ws = std::make_unique<Workspace>();
  kernel.prepare(*ws);
  measure(st, c.q.size(), [&](size_t i) {
    kernel.update(c.q[i], c.qdot[i], *ws);
    benchmark::DoNotOptimize(ws->mu.data());
  });
  st.counters["n"] = c.model.nq();
}

// The kernel's algebra alone (A, J, b, g, Jdot qdot given): the part every route shares.
void BM_KernelAlgebra(benchmark::State& st, const std::string& name) {
  const Case& c = findCase(name);
  const OperationalSpaceKernel kernel = OperationalSpaceKernel::compile(c.model, c.point);
  // The inputs of each state, copied into one (cache-resident) workspace before each call,
  // as in update(); the copies are part of the measured time (a few dozen ns).
  auto ws = std::make_unique<Workspace>();
  kernel.prepare(*ws);
  struct Inputs {
    Eigen::MatrixXd A, J;
    Eigen::VectorXd b, g, jdq;
  };
  std::vector<Inputs> in;
  for (size_t i = 0; i < c.q.size(); ++i) {
    kernel.update(c.q[i], c.qdot[i], *ws);
    in.push_back({ws->A, ws->J, ws->b, ws->g, ws->Jdot_qdot});
  }
  measure(st, c.q.size(), [&](size_t i) {
    ws->A = in[i].A, ws->J = in[i].J, ws->b = in[i].b, ws->g = in[i].g, ws->Jdot_qdot = in[i].jdq;
    kernel.algebra(*ws);
    benchmark::DoNotOptimize(ws->mu.data());
  });
}

// The report path: the public compute(Model, Data) fills the whole OperationalSpaceModel
// report from the kernel's own factors; BM_ReportRefactor is the path before #17, which took
// the kernel's A and J and factored A and Lambda^-1 again (Eigen LLT, two eigendecompositions).
void BM_Report(benchmark::State& st, const std::string& name) {
  const Case& c = findCase(name);
  const opspace::Model model = opspace::Model::referencing(c.model, {c.point});
  opspace::Data data(model);
  measure(st, c.q.size(), [&](size_t i) {
    opspace::compute(model, data, c.q[i], c.qdot[i]);
    benchmark::DoNotOptimize(data.result(0).mu);
  });
  st.counters["n"] = c.model.nq();
}

void BM_ReportRefactor(benchmark::State& st, const std::string& name) {
  const Case& c = findCase(name);
  const OperationalSpaceKernel kernel = OperationalSpaceKernel::compile(c.model, c.point);
  auto ws = std::make_unique<Workspace>();
  kernel.prepare(*ws);
  opspace::OperationalSpaceModel out;
  measure(st, c.q.size(), [&](size_t i) {
    kernel.update(c.q[i], c.qdot[i], *ws);
    out.joint.A = ws->A, out.joint.b = ws->b, out.joint.g = ws->g;
    out.task.p_BP = ws->p_BP, out.task.R_BL = ws->R_BL, out.task.J_o = ws->J_o;
    out.task.Jdot_qdot_o = ws->Jdot_qdot_o, out.task.J = ws->J, out.task.Jdot_qdot = ws->Jdot_qdot;
    opspace::completeOperationalSpaceModel(kernel.name(), {}, out);
    benchmark::DoNotOptimize(out.mu);
  });
  st.counters["n"] = c.model.nq();
}

// The report's spectrum of Lambda^-1 (#21): the fixed-size values-only solver
// (detail/small_symmetric_eigenvalues) against Eigen's SelfAdjointEigenSolver, on the Lambda^-1
// of the case's states; max_diff is the worst difference relative to the largest eigenvalue.
template <bool kEigen>
void BM_SymmetricEigenvalues(benchmark::State& st, const std::string& name) {
  const Case& c = findCase(name);
  const OperationalSpaceKernel kernel = OperationalSpaceKernel::compile(c.model, c.point);
  auto ws = std::make_unique<Workspace>();
  kernel.prepare(*ws);
  std::vector<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, 6>> mats;
  for (size_t i = 0; i < c.q.size(); ++i) {
    kernel.update(c.q[i], c.qdot[i], *ws);
    mats.push_back(ws->Lambda_inv);
  }
  const int m = static_cast<int>(mats[0].rows());
  double worst = 0;
  for (const auto& M : mats) {
    double v[6];
    opspace::detail::smallSymmetricEigenvalues(M.data(), m, m, v);
    const Eigen::VectorXd ref = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(M, Eigen::EigenvaluesOnly).eigenvalues();
    for (int k = 0; k < m; ++k) worst = std::max(worst, std::abs(v[k] - ref(k)) / ref(m - 1));
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, 6>> eig(m);
  measure(st, mats.size(), [&](size_t i) {
    if constexpr (kEigen) {
      eig.compute(mats[i], Eigen::EigenvaluesOnly);
      benchmark::DoNotOptimize(eig.eigenvalues().data());
    } else {
      double v[6];
      opspace::detail::smallSymmetricEigenvalues(mats[i].data(), m, m, v);
      benchmark::DoNotOptimize(v);
    }
  });
  st.counters["max_diff"] = worst;
  st.counters["m"] = m;
}

// The kernel with a smaller workspace bound (MaxDof = 8 or 16), where the chain fits.
template <int Bound>
void BM_KernelBound(benchmark::State& st, const std::string& name) {
  const Case& c = findCase(name);
  const OperationalSpaceKernel kernel = OperationalSpaceKernel::compile(c.model, c.point);
  auto ws = std::make_unique<KernelWorkspace<Bound>>();
  kernel.prepare(*ws);
  measure(st, c.q.size(), [&](size_t i) {
    kernel.update(c.q[i], c.qdot[i], *ws);
    benchmark::DoNotOptimize(ws->mu.data());
  });
  st.counters["n"] = c.model.nq();
}

void BM_Simbody(benchmark::State& st, const std::string& name) {
  const Case& c = findCase(name);
  const OperationalSpaceKernel kernel = OperationalSpaceKernel::compile(c.model, c.point);
  auto ws = std::make_unique<Workspace>(), ref = std::make_unique<Workspace>();
  kernel.prepare(*ws);
  kernel.prepare(*ref);
  SimTK::State s = c.model.defaultState();
  opspace::OperationalSpaceModel osm;
  auto run = [&](size_t i) {
    c.model.setState(s, c.q[i], c.qdot[i]);
    c.model.system().realize(s, SimTK::Stage::Velocity);
    opspace::computeOperationalSpaceModel(c.model, s, c.point, {}, osm);
    benchmark::DoNotOptimize(osm.mu);
  };
  double worst = 0;
  for (size_t i = 0; i < c.q.size(); ++i) {
    run(i);
    kernel.update(c.q[i], c.qdot[i], *ref);
    ws->A = osm.joint.A, ws->b = osm.joint.b, ws->g = osm.joint.g, ws->J = osm.task.J, ws->Jdot_qdot = osm.task.Jdot_qdot;
    ws->Lambda = *osm.Lambda, ws->Jbar = *osm.Jbar, ws->N_T = *osm.N_T, ws->mu = *osm.mu, ws->p = *osm.p;
    worst = std::max(worst, diffFromKernel(*ws, *ref));
  }
  measure(st, c.q.size(), run);
  st.counters["max_diff"] = worst;
  st.counters["n"] = c.model.nq();
}

// The two-rate split: the slow layer (configuration-only coefficients) and the servo step.
void BM_SlowLayer(benchmark::State& st, const std::string& name) {
  const Case& c = findCase(name);
  const OperationalSpaceKernel kernel = OperationalSpaceKernel::compile(c.model, c.point);
  auto ws = std::make_unique<Workspace>();
  auto coef = std::make_unique<opspace::ServoCoefficients<kMax>>();
  kernel.prepare(*ws);
  measure(st, c.q.size(), [&](size_t i) {
    kernel.updateCoefficients(c.q[i], *ws, *coef);
    benchmark::DoNotOptimize(coef->Pi.data());
  });
}
void BM_ServoStep(benchmark::State& st, const std::string& name) {
  const Case& c = findCase(name);
  const OperationalSpaceKernel kernel = OperationalSpaceKernel::compile(c.model, c.point);
  auto ws = std::make_unique<KernelWorkspace<opspace::kKernelSmallDof>>();
  auto coef = std::make_unique<opspace::ServoCoefficients<opspace::kKernelSmallDof>>();
  auto io = std::make_unique<opspace::ServoIO<opspace::kKernelSmallDof>>();
  kernel.prepare(*ws);
  kernel.prepare(*io);
  kernel.updateCoefficients(c.q[0], *ws, *coef);
  io->x_error.setConstant(0.01);
  io->Gamma_0.setConstant(0.1);
  measure(st, c.q.size(), [&](size_t i) {
    opspace::servo(*coef, c.qdot[i], *io);
    benchmark::DoNotOptimize(io->Gamma.data());
  });
}

// Lambda^-1 alone: CRBA + Cholesky (the kernel's route) against the articulated-body route.
void BM_LambdaInvCrba(benchmark::State& st, const std::string& name) {
  const Case& c = findCase(name);
  const OperationalSpaceKernel kernel = OperationalSpaceKernel::compile(c.model, c.point);
  auto ws = std::make_unique<Workspace>();
  kernel.prepare(*ws);
  measure(st, c.q.size(), [&](size_t i) {
    kernel.lambdaInverse(c.q[i], *ws);
    benchmark::DoNotOptimize(ws->Lambda_inv.data());
  });
}
void BM_LambdaInvArticulated(benchmark::State& st, const std::string& name) {
  const Case& c = findCase(name);
  const OperationalSpaceKernel kernel = OperationalSpaceKernel::compile(c.model, c.point);
  auto ws = std::make_unique<Workspace>();
  kernel.prepare(*ws);
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor, 6, 6> Linv;
  measure(st, c.q.size(), [&](size_t i) {
    kernel.inverseInertiaRecursive(c.q[i], *ws, Linv);
    benchmark::DoNotOptimize(Linv.data());
  });
}

#ifdef OPSPACE_HAVE_MUJOCO
struct MujocoRoute {
  explicit MujocoRoute(const Case& c) {
    // MuJoCo reads URDF; fixed links are fused into their parents (its default for URDF).
    std::string xml = c.urdf_xml;
    const size_t at = xml.find('>', xml.find("<robot"));
    xml.insert(at + 1, "<mujoco><compiler discardvisual=\"true\" fusestatic=\"true\"/></mujoco>");
    char path[] = "/tmp/opspace_bench_XXXXXX.urdf";
    const int fd = mkstemps(path, 5);
    if (fd < 0) throw std::runtime_error("bench_kernel: cannot write a temporary URDF for MuJoCo");
    if (write(fd, xml.data(), xml.size()) != static_cast<ssize_t>(xml.size())) throw std::runtime_error("bench_kernel: short write");
    close(fd);
    char error[1000] = "";
    m = mj_loadXML(path, nullptr, error, sizeof error);
    std::remove(path);
    if (!m) throw std::runtime_error(std::string("bench_kernel: MuJoCo cannot load ") + c.name + ": " + error);
    d = mj_makeData(m);
    nv = m->nv;
    // MuJoCo numbers a tree's joints depth first, the model in document order: map them by
    // name (for a chain the two orders agree). The point's link is fused into the body of the
    // model's last joint (the shipped arms' flange, the random chains' and trees' tip).
    const std::vector<std::string>& names = c.model.coordinateNames();
    if (static_cast<int>(names.size()) != nv) return;  // BM_MuJoCo reports the mismatch
    for (const std::string& name : names) {
      const int id = mj_name2id(m, mjOBJ_JOINT, name.c_str());
      if (id < 0) throw std::runtime_error("bench_kernel: MuJoCo's model of " + c.name + " has no joint " + name);
      dof.push_back(m->jnt_dofadr[id]);
      qpos.push_back(m->jnt_qposadr[id]);
    }
    body = m->jnt_bodyid[mj_name2id(m, mjOBJ_JOINT, names.back().c_str())];
  }
  ~MujocoRoute() {
    mj_deleteData(d);
    mj_deleteModel(m);
  }
  // The point, in the base frame, is the kernel's p_BP (the fused tip moves with `body`).
  void update(const Eigen::VectorXd& q, const Eigen::VectorXd& qdot, const OperationalSpaceKernel& kernel, Workspace& ws,
              const Eigen::Vector3d& point) {
    for (int i = 0; i < nv; ++i) d->qpos[qpos[i]] = q(i), d->qvel[dof[i]] = qdot(i), d->qacc[i] = 0;
    mj_kinematics(m, d);
    mj_comPos(m, d);
    mj_crb(m, d);
    mj_fullM(m, M, d->qM);
    for (int r = 0; r < nv; ++r)
      for (int k = 0; k < nv; ++k) ws.A(r, k) = M[dof[r] * nv + dof[k]];
    mj_jac(m, d, jacp, jacr, point.data(), body);
    for (int k = 0; k < nv; ++k)
      for (int r = 0; r < 3; ++r) ws.J_o(r, k) = jacp[r * nv + dof[k]], ws.J_o(r + 3, k) = jacr[r * nv + dof[k]];
    // g: the bias with the body velocities zeroed; b: with them, minus g.
    std::fill(d->cvel, d->cvel + 6 * m->nbody, 0.0);
    std::fill(d->cdof_dot, d->cdof_dot + 6 * nv, 0.0);
    mj_rne(m, d, 0, g);
    mj_comVel(m, d);
    mj_rne(m, d, 0, bg);
    for (int k = 0; k < nv; ++k) ws.g(k) = g[dof[k]], ws.b(k) = bg[dof[k]] - g[dof[k]];
    // Jdot qdot: body accelerations at qacc = 0 (cacc carries the -gravity offset at the root).
    mj_rnePostConstraint(m, d);
    const mjtNum* cacc = d->cacc + 6 * body;
    const mjtNum* cvel = d->cvel + 6 * body;
    const mjtNum* o = d->subtree_com + 3 * m->body_rootid[body];
    const Eigen::Vector3d r = point - Eigen::Vector3d(o[0], o[1], o[2]);
    const Eigen::Vector3d w(cvel[0], cvel[1], cvel[2]), v0(cvel[3], cvel[4], cvel[5]);
    const Eigen::Vector3d alpha(cacc[0], cacc[1], cacc[2]), a0(cacc[3], cacc[4], cacc[5]);
    const Eigen::Vector3d v = v0 + w.cross(r);
    const Eigen::Vector3d gravity(m->opt.gravity[0], m->opt.gravity[1], m->opt.gravity[2]);
    Eigen::Matrix<double, 6, 1> jdq;
    jdq << a0 + alpha.cross(r) + w.cross(v) + gravity, alpha;
    ws.Jdot_qdot_o = jdq;
    const std::vector<int>& rows = kernel_rows;
    for (size_t k = 0; k < rows.size(); ++k) {
      ws.J.row(static_cast<Eigen::Index>(k)) = ws.J_o.row(rows[k]);
      ws.Jdot_qdot(static_cast<Eigen::Index>(k)) = jdq(rows[k]);
    }
    kernel.algebra(ws);
  }
  mjModel* m = nullptr;
  mjData* d = nullptr;
  int body = 0, nv = 0;
  std::vector<int> dof, qpos;  ///< MuJoCo's dof and qpos index of each model coordinate
  std::vector<int> kernel_rows;
  mjtNum M[kMax * kMax], jacp[3 * kMax], jacr[3 * kMax], g[kMax], bg[kMax];
};

void BM_MuJoCo(benchmark::State& st, const std::string& name) {
  const Case& c = findCase(name);
  const OperationalSpaceKernel kernel = OperationalSpaceKernel::compile(c.model, c.point);
  auto route = std::make_unique<MujocoRoute>(c);
  route->kernel_rows = c.point.task.rows;
  if (route->nv != c.model.nq()) {
    st.SkipWithError("MuJoCo's model has a different number of speeds");
    return;
  }
  auto ws = std::make_unique<Workspace>(), ref = std::make_unique<Workspace>();
  kernel.prepare(*ws);
  kernel.prepare(*ref);
  // The point's position comes from the state; each state's point is precomputed by the
  // kernel so that MuJoCo's mj_jac is asked for the same point (a lookup, not timed work).
  std::vector<Eigen::Vector3d> points;
  double worst = 0;
  for (size_t i = 0; i < c.q.size(); ++i) {
    kernel.update(c.q[i], c.qdot[i], *ref);
    points.push_back(ref->p_BP);
    route->update(c.q[i], c.qdot[i], kernel, *ws, points.back());
    worst = std::max(worst, diffFromKernel(*ws, *ref));
  }
  measure(st, c.q.size(), [&](size_t i) {
    route->update(c.q[i], c.qdot[i], kernel, *ws, points[i]);
    benchmark::DoNotOptimize(ws->mu.data());
  });
  st.counters["max_diff"] = worst;
  st.counters["n"] = c.model.nq();
}
#endif

#ifdef OPSPACE_HAVE_KDL
struct KdlRoute {
  KdlRoute(const Case& c, const Eigen::Vector3d& gravity) {
    KDL::Tree tree;
    if (!kdl_parser::treeFromString(c.urdf_xml, tree)) throw std::runtime_error("bench_kernel: KDL cannot parse " + c.name);
    if (!tree.getChain(tree.getRootSegment()->first, c.point.link, chain))
      throw std::runtime_error("bench_kernel: KDL: no chain to " + c.point.link);
    n = static_cast<int>(chain.getNrOfJoints());
    dyn = std::make_unique<KDL::ChainDynParam>(chain, KDL::Vector(gravity.x(), gravity.y(), gravity.z()));
    jac = std::make_unique<KDL::ChainJntToJacSolver>(chain);
    jacdot = std::make_unique<KDL::ChainJntToJacDotSolver>(chain);
    fk = std::make_unique<KDL::ChainFkSolverPos_recursive>(chain);
    q = KDL::JntArray(static_cast<unsigned>(n));
    qd = KDL::JntArray(static_cast<unsigned>(n));
    cor = KDL::JntArray(static_cast<unsigned>(n));
    grav = KDL::JntArray(static_cast<unsigned>(n));
    M = KDL::JntSpaceInertiaMatrix(static_cast<unsigned>(n));
    J = KDL::Jacobian(static_cast<unsigned>(n));
  }
  // The point is the tip link's origin (the benchmark's operational point, p_L = 0).
  void update(const Eigen::VectorXd& qv, const Eigen::VectorXd& qdv, const OperationalSpaceKernel& kernel, Workspace& ws) {
    for (int i = 0; i < n; ++i) q(static_cast<unsigned>(i)) = qv(i), qd(static_cast<unsigned>(i)) = qdv(i);
    dyn->JntToMass(q, M);
    dyn->JntToCoriolis(q, qd, cor);
    dyn->JntToGravity(q, grav);
    jac->JntToJac(q, J);
    KDL::Twist t;
    jacdot->JntToJacDot(KDL::JntArrayVel(q, qd), t);
    fk->JntToCart(q, tip);
    ws.A = M.data;
    ws.b = cor.data;
    ws.g = grav.data;
    ws.J_o = J.data;
    ws.p_BP = Eigen::Vector3d(tip.p.x(), tip.p.y(), tip.p.z());
    Eigen::Matrix<double, 6, 1> jdq;
    jdq << t.vel.x(), t.vel.y(), t.vel.z(), t.rot.x(), t.rot.y(), t.rot.z();
    for (size_t k = 0; k < rows.size(); ++k) {
      ws.J.row(static_cast<Eigen::Index>(k)) = ws.J_o.row(rows[k]);
      ws.Jdot_qdot(static_cast<Eigen::Index>(k)) = jdq(rows[k]);
    }
    kernel.algebra(ws);
  }
  KDL::Chain chain;
  int n = 0;
  std::unique_ptr<KDL::ChainDynParam> dyn;
  std::unique_ptr<KDL::ChainJntToJacSolver> jac;
  std::unique_ptr<KDL::ChainJntToJacDotSolver> jacdot;
  std::unique_ptr<KDL::ChainFkSolverPos_recursive> fk;
  KDL::JntArray q, qd, cor, grav;
  KDL::JntSpaceInertiaMatrix M;
  KDL::Jacobian J;
  KDL::Frame tip;
  std::vector<int> rows;
};

void BM_KDL(benchmark::State& st, const std::string& name) {
  const Case& c = findCase(name);
  const OperationalSpaceKernel kernel = OperationalSpaceKernel::compile(c.model, c.point);
  auto route = std::make_unique<KdlRoute>(c, c.model.options().gravity);
  route->rows = c.point.task.rows;
  auto ws = std::make_unique<Workspace>(), ref = std::make_unique<Workspace>();
  kernel.prepare(*ws);
  kernel.prepare(*ref);
  double worst = 0;
  for (size_t i = 0; i < c.q.size(); ++i) {
    kernel.update(c.q[i], c.qdot[i], *ref);
    route->update(c.q[i], c.qdot[i], kernel, *ws);
    worst = std::max(worst, diffFromKernel(*ws, *ref));
  }
  measure(st, c.q.size(), [&](size_t i) {
    route->update(c.q[i], c.qdot[i], kernel, *ws);
    benchmark::DoNotOptimize(ws->mu.data());
  });
  st.counters["max_diff"] = worst;
  st.counters["n"] = c.model.nq();
}
#endif

#ifdef OPSPACE_HAVE_PINOCCHIO
// Pinocchio's leanest passes (BM_Pinocchio) or its fused computeAllTerms
// (BM_PinocchioAllTerms), and the point's frame Jacobian and classical acceleration
// (pinocchio_route.cpp), on the kernel's compiled joints, then the kernel's algebra.
template <bool kLean>
void BM_Pinocchio(benchmark::State& st, const std::string& name) {
  const Case& c = findCase(name);
  const OperationalSpaceKernel kernel = OperationalSpaceKernel::compile(c.model, c.point);
  auto ws = std::make_unique<Workspace>(), ref = std::make_unique<Workspace>();
  kernel.prepare(*ws);
  kernel.prepare(*ref);
  // Every case's point is on the link of its last coordinate's joint; its offset in that joint's
  // moving frame from the kernel's pose at one state.
  int body = -1;
  std::vector<opspace::bench::PinocchioJoint> joints;
  for (size_t k = 0; k < kernel.joints().size(); ++k) {
    const opspace::KernelJoint& j = kernel.joints()[k];
    if (j.q == c.model.nq() - 1) body = static_cast<int>(k);
    joints.push_back({j.parent, j.revolute, j.q, j.R_PF, j.p_PF, j.mass, j.mass_moment, j.I_M});
  }
  if (body < 0) {
    st.SkipWithError("no joint carries the last coordinate");
    return;
  }
  kernel.update(c.q[0], c.qdot[0], *ref);
  const Eigen::Vector3d p_M = ref->R[static_cast<size_t>(body)].transpose() * (ref->p_BP - ref->origin[static_cast<size_t>(body)]);
  opspace::bench::PinocchioRoute route(joints, body, p_M, c.model.options().gravity, kLean);
  const std::vector<int>& rows = c.point.task.rows;
  auto update = [&](size_t i) {
    route.update(c.q[i], c.qdot[i], ws->A, ws->J_o, ws->b, ws->g, ws->Jdot_qdot_o);
    for (size_t k = 0; k < rows.size(); ++k) {
      ws->J.row(static_cast<Eigen::Index>(k)) = ws->J_o.row(rows[k]);
      ws->Jdot_qdot(static_cast<Eigen::Index>(k)) = ws->Jdot_qdot_o(rows[k]);
    }
    kernel.algebra(*ws);
  };
  double worst = 0;
  for (size_t i = 0; i < c.q.size(); ++i) {
    kernel.update(c.q[i], c.qdot[i], *ref);
    update(i);
    worst = std::max(worst, diffFromKernel(*ws, *ref));
  }
  measure(st, c.q.size(), [&](size_t i) {
    update(i);
    benchmark::DoNotOptimize(ws->mu.data());
  });
  st.counters["max_diff"] = worst;
  st.counters["n"] = c.model.nq();
}
#endif

void registerAll() {
  const std::vector<std::string> peers_cases = {"panda", "puma560", "chain3", "chain6", "chain7", "chain12",
                                                 "chain24", "tree24", "chain48", "tree48"};
  for (const std::string& c : peers_cases) {
    benchmark::RegisterBenchmark(("BM_Kernel/" + c).c_str(), BM_Kernel, c);
    benchmark::RegisterBenchmark(("BM_KernelAlgebra/" + c).c_str(), BM_KernelAlgebra, c);
    benchmark::RegisterBenchmark(("BM_Report/" + c).c_str(), BM_Report, c);
    benchmark::RegisterBenchmark(("BM_ReportRefactor/" + c).c_str(), BM_ReportRefactor, c);
    if (findCase(c).model.nq() <= opspace::kKernelSmallDof)
      benchmark::RegisterBenchmark(("BM_KernelSmall/" + c).c_str(), BM_KernelBound<opspace::kKernelSmallDof>, c);
    if (findCase(c).model.nq() <= opspace::kKernelLargeDof)
      benchmark::RegisterBenchmark(("BM_KernelBound16/" + c).c_str(), BM_KernelBound<opspace::kKernelLargeDof>, c);
    benchmark::RegisterBenchmark(("BM_Simbody/" + c).c_str(), BM_Simbody, c);
#ifdef OPSPACE_HAVE_MUJOCO
    benchmark::RegisterBenchmark(("BM_MuJoCo/" + c).c_str(), BM_MuJoCo, c);
#endif
#ifdef OPSPACE_HAVE_PINOCCHIO
    benchmark::RegisterBenchmark(("BM_Pinocchio/" + c).c_str(), BM_Pinocchio<true>, c);
    benchmark::RegisterBenchmark(("BM_PinocchioAllTerms/" + c).c_str(), BM_Pinocchio<false>, c);
#endif
#ifdef OPSPACE_HAVE_KDL
    // KDL's ChainDynParam models the base-to-tip chain alone: not a peer on a tree, whose other
    // branches load the chain.
    if (c.rfind("tree", 0) != 0) benchmark::RegisterBenchmark(("BM_KDL/" + c).c_str(), BM_KDL, c);
#endif
    benchmark::RegisterBenchmark(("BM_LambdaInvCrba/" + c).c_str(), BM_LambdaInvCrba, c);
    benchmark::RegisterBenchmark(("BM_LambdaInvArticulated/" + c).c_str(), BM_LambdaInvArticulated, c);
  }
  for (const std::string& c : {std::string("panda"), std::string("puma560"), std::string("chain3")}) {
    benchmark::RegisterBenchmark(("BM_SymmetricEigenvalues/" + c).c_str(), BM_SymmetricEigenvalues<false>, c);
    benchmark::RegisterBenchmark(("BM_SymmetricEigenvaluesEigen/" + c).c_str(), BM_SymmetricEigenvalues<true>, c);
  }
  for (const std::string& c : {std::string("panda"), std::string("puma560")}) {
    benchmark::RegisterBenchmark(("BM_SlowLayer/" + c).c_str(), BM_SlowLayer, c);
    benchmark::RegisterBenchmark(("BM_ServoStep/" + c).c_str(), BM_ServoStep, c);
  }
  for (int n = 2; n <= 12; ++n) {
    const std::string c = "chain" + std::to_string(n);
    if (n == 3 || n == 6 || n == 7 || n == 12) continue;  // registered above
    benchmark::RegisterBenchmark(("BM_Kernel/" + c).c_str(), BM_Kernel, c);
    benchmark::RegisterBenchmark(("BM_Simbody/" + c).c_str(), BM_Simbody, c);
  }
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  registerAll();
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
