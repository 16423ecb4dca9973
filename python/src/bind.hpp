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

/// opspace.Model: an opspace::Model (immutable, cheap to copy) and the scratch Data that
/// model.compute() uses (the GIL is held through a single compute, so one is enough).
struct PyModel {
  explicit PyModel(Model m) : model(std::move(m)), scratch(std::make_shared<Data>(model)) {}
  Model model;
  std::shared_ptr<Data> scratch;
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
  int point = 0;
  std::string link;
  std::string task;  ///< "vx,vy,vz,wx,wy,wz"
};

/// The operational-space options from the Python keywords (policy text and tolerance).
OperationalSpaceOptions optionsArg(const std::string& policy, double relative_tolerance);
/// q (size nq) and qdot (size nv; None: zeros) for a model.
Eigen::VectorXd qArg(const Model& model, const py::handle& q);
Eigen::VectorXd qdotArg(const Model& model, const py::handle& qdot);
/// A bad point index is a BadInput naming the model and how many points it has.
int pointArg(const Model& model, int point);

PyObject* badInputType();

void bindErrors(py::module_& m);
void bindModel(py::module_& m);
void bindBatch(py::module_& m);
void bindOrientation(py::module_& m);
void bindSystems(py::module_& m);
void bindSimulation(py::module_& m);
void bindStudies(py::module_& m);

}  // namespace opspace::python
