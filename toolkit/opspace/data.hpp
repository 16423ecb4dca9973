#pragma once
// opspace::Data: the per-thread half of the Model/Data split: the workspace of the route the
// model uses (kernel workspaces, or a Simbody state) and the outputs of the last compute(). One
// Data per thread; a Data works only with the Model it was made for (compute() checks).
// Workspaces are sized once, here: a kernel workspace of the 16-joint bound, or of the 64-joint
// bound for a larger model. After the first compute() the kernel route allocates nothing: the
// report keeps its storage from call to call (test_kernel_allocations). A state where Lambda^-1
// is singular takes the policy path, which empties the optional results (Lambda, Jbar, ...);
// the next regular state allocates them once again.

#include <memory>
#include <vector>

#include <opspace/dynamics/operational_space_model.hpp>
#include <opspace/model.hpp>

namespace opspace {

class Data {
 public:
  explicit Data(const Model& model);
  ~Data();
  Data(Data&&) noexcept;
  Data& operator=(Data&&) noexcept;
  Data(const Data&) = delete;
  Data& operator=(const Data&) = delete;

  /// The operational-space model of point i at the last compute() (A, b, g in .joint; J, J_o,
  /// Jdot qdot in .task; Lambda^-1, Lambda, Jbar, N^T, mu, p, eigenvalues, rank, singular).
  const OperationalSpaceModel& result(int i = 0) const;  ///< throws BadInput for a bad index
  const std::vector<OperationalSpaceModel>& results() const;
  /// How many compute() calls this Data has seen.
  long computeCount() const;

  struct Impl;  ///< opaque
  Impl& impl() { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace opspace
