#pragma once
// What the module's parts share: the Python-side holders of a Model, a Data and a result, and
// the functions each part registers its bindings with (module.cpp calls them in order).
#include <memory>
#include <string>

#include <opspace/compute.hpp>
#include <opspace/data.hpp>
#include <opspace/model.hpp>

#include "convert.hpp"

namespace opspace::python {

/// opspace.Model: an opspace::Model (immutable, cheap to copy) and the Datas model.compute()
/// fills. A Result keeps the Data it reads alive (and unchanged: a Data is filled again only when
/// nothing but the pool holds it), so that model.compute() copies nothing; in a loop two Datas
/// alternate. The GIL is held through model.compute(), which serialises the pool.
struct PyModel {
  explicit PyModel(Model m) : model(std::move(m)) {}
  PyModel(const PyModel& other) : model(other.model) {}  // a copy starts its own pool
  PyModel& operator=(const PyModel&) = delete;
  /// A Data no Result refers to, from the pool; null when every pooled Data is held by Results
  /// (then compute into scratch() and copy: a kept Result must not pin a whole Data each).
  std::shared_ptr<Data> freeData() const;
  Data& scratch() const;
  Model model;

 private:
  mutable std::vector<std::shared_ptr<Data>> pool_;
  mutable std::unique_ptr<Data> scratch_;
};

/// opspace.Data: one per thread, as in C++; opspace.compute(model, data, q, qdot) fills it.
struct PyData {
  explicit PyData(const PyModel& m) : model(m.model), data(std::make_unique<Data>(model)) {}
  Model model;
  std::unique_ptr<Data> data;
};

/// opspace.Result: a snapshot of one operational point's model at one state (never changes).
struct PyResult {
  std::shared_ptr<const OperationalSpaceModel> osm;
  Model model;  ///< for the point's link and task (a shared handle: cheap)
  int point = 0;
};

/// model.compute: into a free pooled Data (the Result keeps it), else into the scratch Data and copied.
PyResult modelCompute(PyModel& pm, const py::handle& q, const py::handle& qdot, int point, const OperationalSpaceOptions& options);
/// The operational-space options from the Python keywords (policy text and tolerance).
OperationalSpaceOptions optionsArg(const std::string& policy, double relative_tolerance);
/// q (size nq) and qdot (size nv; None: zeros) for a model.
Eigen::VectorXd qArg(const Model& model, const py::handle& q);
Eigen::VectorXd qdotArg(const Model& model, const py::handle& qdot);
/// A bad point index is a BadInput naming the model and how many points it has.
int pointArg(const Model& model, int point);

/// compute_batch's stacking (bind_batch.cpp), shared with the C++ baseline of the benchmark:
/// the per-sample sizes of the 16 stacked quantities, and the writer of quantity `id`.
std::vector<Eigen::Index> stackedSizes(int n, int m);
void put(size_t id, const OperationalSpaceModel& r, double* out, Eigen::Index size);

void bindErrors(py::module_& m);
void bindModel(py::module_& m);
void bindBatch(py::module_& m);
void bindOrientation(py::module_& m);
void bindSystems(py::module_& m);
void bindSimulation(py::module_& m);
void bindStudies(py::module_& m);
void bindBenchmark(py::module_& m);
void bindView(py::module_& m);

}  // namespace opspace::python
