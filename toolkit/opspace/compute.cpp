#include <opspace/compute.hpp>

#include <Simbody.h>

#include <cmath>
#include <sstream>

#include <opspace/dynamics/operational_space_kernel.hpp>
#include <opspace/errors.hpp>

namespace opspace {

struct Data::Impl {
  Model model;
  // Kernel route, one workspace per point, with the bound that holds the model:
  // up to 16 joints in `workspaces`, up to 64 in `workspaces_max` (sized once, here).
  std::vector<std::unique_ptr<KernelWorkspace<kKernelLargeDof>>> workspaces;
  std::vector<std::unique_ptr<KernelWorkspace<kKernelMaxDof>>> workspaces_max;
  std::unique_ptr<SimTK::State> state;                                        ///< Simbody route
  std::vector<OperationalSpaceModel> results;
  long count = 0;
};

Data::Data(const Model& model) : impl_(std::make_unique<Impl>(Impl{model, {}, {}, {}, {}, 0})) {
  impl_->results.resize(static_cast<size_t>(model.pointCount()));
  if (model.route() == ModelRoute::Kernel) {
    // One bound for the model: every point's kernel has the model's joint count.
    const bool large = model.kernel(0).dof() > kKernelLargeDof;
    for (int i = 0; i < model.pointCount(); ++i) {
      if (!large) {
        auto ws = std::make_unique<KernelWorkspace<kKernelLargeDof>>();
        model.kernel(i).prepare(*ws);
        impl_->workspaces.push_back(std::move(ws));
      } else {
        auto ws = std::make_unique<KernelWorkspace<kKernelMaxDof>>();
        model.kernel(i).prepare(*ws);
        impl_->workspaces_max.push_back(std::move(ws));
      }
    }
  } else {
    impl_->state = std::make_unique<SimTK::State>(model.robot().defaultState());
  }
}
Data::~Data() = default;
Data::Data(Data&&) noexcept = default;
Data& Data::operator=(Data&&) noexcept = default;

const OperationalSpaceModel& Data::result(int i) const {
  if (i < 0 || i >= static_cast<int>(impl_->results.size()))
    throw BadInput("opspace::Data: no result " + std::to_string(i) + " (the model has " +
                   std::to_string(impl_->results.size()) + " operational points)");
  if (impl_->count == 0) throw BadInput("opspace::Data: no result yet (call compute() first)");
  return impl_->results[static_cast<size_t>(i)];
}
const std::vector<OperationalSpaceModel>& Data::results() const { return impl_->results; }
long Data::computeCount() const { return impl_->count; }

namespace {
void checkPair(const Model& model, Data::Impl& d) {
  if (!d.model.sameAs(model))
    throw BadInput("opspace::compute: this Data was made for model '" + d.model.name() + "', not for '" + model.name() +
                   "' (make one Data per Model)");
}

void checkVector(const Model& model, const Eigen::Ref<const Eigen::VectorXd>& v, Eigen::Index size, const char* what) {
  if (v.size() != size)
    throw BadInput("opspace::compute: " + std::string(what) + " has " + std::to_string(v.size()) + " entries; '" +
                   model.name() + "' needs " + std::to_string(size));
  for (Eigen::Index i = 0; i < v.size(); ++i)
    if (!std::isfinite(v(i)))
      throw BadInput("opspace::compute: " + std::string(what) + "[" + std::to_string(i) + "] is not finite");
}

bool allFinite(const Eigen::Ref<const Eigen::VectorXd>& v) {
  for (Eigen::Index i = 0; i < v.size(); ++i)
    if (!std::isfinite(v(i))) return false;
  return true;
}

// Finite inputs can still give non-finite results: b grows like |qdot|^2 and overflows past
// about 1e154 rad/s. Those are never returned as numbers (docs/reliability.md): compute throws
// Singular, the numerical-failure error (exit 1), which a simulation's controller guard turns
// into the end of the run with its partial trajectory. The check reads the vectors only; A and J
// enter through the eigenvalues of Lambda^-1.
void checkResultsFinite(const Model& model, const Data::Impl& d, const Eigen::Ref<const Eigen::VectorXd>& q,
                        const Eigen::Ref<const Eigen::VectorXd>& qdot) {
  for (const OperationalSpaceModel& r : d.results) {
    std::string bad;
    auto check = [&bad](const Eigen::Ref<const Eigen::VectorXd>& v, const char* name) {
      if (!allFinite(v)) bad += (bad.empty() ? "" : ", ") + std::string(name);
    };
    check(r.joint.b, "b");
    check(r.joint.g, "g");
    check(r.task.Jdot_qdot, "Jdot qdot");
    check(r.task.p_BP, "the point's position");
    check(r.Lambda_inv_eigenvalues, "the eigenvalues of Lambda^-1");
    if (r.mu) check(*r.mu, "mu");
    if (r.p) check(*r.p, "p");
    if (bad.empty()) continue;
    std::ostringstream s;
    s << "opspace::compute: at this state the results of '" << model.name() << "' are not finite (" << bad
      << "): the state is beyond double precision (max |q| = " << q.cwiseAbs().maxCoeff()
      << ", max |qdot| = " << qdot.cwiseAbs().maxCoeff() << "; velocity terms grow like |qdot|^2)";
    throw Singular(s.str());  // a numerical failure (exit 1): a diverging simulation ends there, keeping its trajectory
  }
}

template <int MaxDof>
void computeKernel(const Model& model, std::vector<std::unique_ptr<KernelWorkspace<MaxDof>>>& workspaces,
                   std::vector<OperationalSpaceModel>& results, const Eigen::Ref<const Eigen::VectorXd>& q,
                   const Eigen::Ref<const Eigen::VectorXd>& qdot, const OperationalSpaceOptions& options) {
  auto& ws0 = *workspaces[0];
  for (auto& ws : workspaces) ws->relative_tolerance = options.relative_tolerance;
  const OperationalSpaceKernel& k0 = model.kernel(0);
  k0.update(q, qdot, ws0);  // the joint-space pass, once
  reportKernelUpdate(k0, ws0, options, results[0]);
  for (int i = 1; i < model.pointCount(); ++i) {
    auto& ws = *workspaces[static_cast<size_t>(i)];
    model.kernel(i).updateFrom(k0, ws0, ws);
    reportKernelUpdate(model.kernel(i), ws, options, results[static_cast<size_t>(i)]);
  }
}
void computeSimbody(const Model& model, Data::Impl& d, const SimTK::State& state, const OperationalSpaceOptions& options) {
  for (int i = 0; i < model.pointCount(); ++i)
    computeOperationalSpaceModel(model.robot(), state, model.point(i), options, d.results[static_cast<size_t>(i)]);
}
}  // namespace

void compute(const Model& model, Data& data, const Eigen::Ref<const Eigen::VectorXd>& q,
             const Eigen::Ref<const Eigen::VectorXd>& qdot, const OperationalSpaceOptions& options) {
  Data::Impl& d = data.impl();
  checkPair(model, d);
  checkVector(model, q, model.nq(), "q");
  checkVector(model, qdot, model.nv(), "qdot");
  if (model.route() == ModelRoute::Kernel) {
    if (!d.workspaces.empty())
      computeKernel(model, d.workspaces, d.results, q, qdot, options);
    else
      computeKernel(model, d.workspaces_max, d.results, q, qdot, options);
  } else {
    model.robot().setState(*d.state, q, qdot);
    computeSimbody(model, d, *d.state, options);
  }
  checkResultsFinite(model, d, q, qdot);
  ++d.count;
}

void compute(const Model& model, Data& data, const SimTK::State& state, const OperationalSpaceOptions& options) {
  Data::Impl& d = data.impl();
  checkPair(model, d);
  if (state.getSystemStage() < SimTK::Stage::Velocity)
    throw BadInput("opspace::compute: the state of '" + model.name() + "' is not realized to Stage::Velocity");
  if (model.route() == ModelRoute::Kernel) {
    const Eigen::VectorXd q = model.robot().q(state), qdot = model.robot().qdot(state);
    if (!d.workspaces.empty())
      computeKernel(model, d.workspaces, d.results, q, qdot, options);
    else
      computeKernel(model, d.workspaces_max, d.results, q, qdot, options);
    checkResultsFinite(model, d, q, qdot);
  } else {
    computeSimbody(model, d, state, options);
    checkResultsFinite(model, d, model.robot().q(state), model.robot().qdot(state));
  }
  ++d.count;
}

}  // namespace opspace
