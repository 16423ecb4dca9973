// Model.compute_batch: the operational-space model at many configurations at once. The inputs
// are copied and checked with the GIL held; then the GIL is released and C++ threads, each with
// its own Data, write straight into the stacked numpy arrays (sample k into row k, whatever the
// thread count: the numbers do not depend on it).
#include <algorithm>
#include <limits>
#include <map>
#include <thread>

#include <pybind11/stl.h>

#include "bind.hpp"

namespace opspace::python {

namespace {

/// The stacked quantities and the shape of one sample of each (m task rows, n speeds).
struct Quantity {
  const char* name;
  int rows_kind;  // 0: n, 1: m, 2: 3, 3: 6
  int cols_kind;  // -1: a vector; else like rows_kind
};
constexpr Quantity kQuantities[] = {
    {"A", 0, 0},          {"b", 0, -1},         {"g", 0, -1},      {"J_o", 3, 0},
    {"Jdot_qdot_o", 3, -1}, {"J", 1, 0},        {"Jdot_qdot", 1, -1}, {"position", 2, -1},
    {"Lambda_inv", 1, 1}, {"Lambda_inv_eigenvalues", 1, -1},   {"Lambda", 1, 1},
    {"Lambda_eigenvalues", 1, -1},              {"Jbar", 0, 1},    {"N_T", 0, 0},
    {"mu", 1, -1},        {"p", 1, -1},
};

struct BatchResult {
  py::dict arrays;
  long samples = 0;
  int threads = 0;
};

int dim(int kind, int n, int m) { return kind == 0 ? n : kind == 1 ? m : kind == 2 ? 3 : 6; }

}  // namespace

/// Writes quantity `id` (an index into kQuantities) of one sample, row-major, at `out`; NaN where
/// it is absent.
void put(size_t id, const OperationalSpaceModel& r, double* out, Eigen::Index size) {
  auto matrix = [&](const Eigen::MatrixXd& M) {
    Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(out, M.rows(), M.cols()) = M;
  };
  auto vector = [&](const Eigen::VectorXd& v) { Eigen::Map<Eigen::VectorXd>(out, v.size()) = v; };
  auto absent = [&] { std::fill(out, out + size, std::numeric_limits<double>::quiet_NaN()); };
  switch (id) {
    case 0: return matrix(r.joint.A);
    case 1: return vector(r.joint.b);
    case 2: return vector(r.joint.g);
    case 3: return matrix(r.task.J_o);
    case 4: return vector(r.task.Jdot_qdot_o);
    case 5: return matrix(r.task.J);
    case 6: return vector(r.task.Jdot_qdot);
    case 7: return vector(r.task.p_BP);
    case 8: return matrix(r.Lambda_inv);
    case 9: return vector(r.Lambda_inv_eigenvalues);
    case 10: return r.Lambda ? matrix(*r.Lambda) : absent();
    case 11: return r.Lambda_eigenvalues ? vector(*r.Lambda_eigenvalues) : absent();
    case 12: return r.Jbar ? matrix(*r.Jbar) : absent();
    case 13: return r.N_T ? matrix(*r.N_T) : absent();
    case 14: return r.mu ? vector(*r.mu) : absent();
    case 15: return r.p ? vector(*r.p) : absent();
    default: return absent();
  }
}
static_assert(sizeof(kQuantities) / sizeof(kQuantities[0]) == 16, "put() covers every quantity");

std::vector<Eigen::Index> stackedSizes(int n, int m) {
  std::vector<Eigen::Index> sizes;
  for (const Quantity& q : kQuantities) sizes.push_back(dim(q.rows_kind, n, m) * (q.cols_kind >= 0 ? dim(q.cols_kind, n, m) : 1));
  return sizes;
}

namespace {

constexpr int kMaxThreads = 256;

struct Failure {
  long sample = std::numeric_limits<long>::max();
  std::exception_ptr error;
};

BatchResult computeBatch(const PyModel& pm, const py::handle& Q_in, const py::handle& Qdot_in, int point, int threads,
                         const std::string& policy, double relative_tolerance, const py::handle& which) {
  const Model& model = pm.model;
  const int k_point = pointArg(model, point);
  const OperationalSpaceOptions options = optionsArg(policy, relative_tolerance);
  const Eigen::MatrixXd Q = matrixArg(Q_in, "Q", -1, model.nq());
  const long N = Q.rows();
  const Eigen::MatrixXd Qdot = Qdot_in.is_none() ? Eigen::MatrixXd::Zero(N, model.nv()) : matrixArg(Qdot_in, "Qdot", N, model.nv());
  if (threads < 0 || threads > kMaxThreads)
    throw BadInput("threads must be in [0, " + std::to_string(kMaxThreads) + "] (0: all cores), got " + std::to_string(threads));
  std::vector<const Quantity*> chosen;
  if (which.is_none()) {
    for (const Quantity& q : kQuantities) chosen.push_back(&q);
  } else {
    if (py::isinstance<py::str>(which)) throw BadInput("quantities: expected a list of names, got a str");
    for (const py::handle h : py::iter(which)) {
      if (!py::isinstance<py::str>(h)) throw BadInput("quantities: expected names (str), got a " + typeName(h));
      const std::string name = py::str(h);
      const Quantity* found = nullptr;
      for (const Quantity& q : kQuantities)
        if (name == q.name) found = &q;
      if (!found) {
        std::string known;
        for (const Quantity& q : kQuantities) known += std::string(known.empty() ? "" : ", ") + q.name;
        throw BadInput("quantities: unknown quantity '" + name + "' (known: " + known + ")");
      }
      if (std::find(chosen.begin(), chosen.end(), found) != chosen.end())
        throw BadInput("quantities: '" + name + "' is listed twice");
      chosen.push_back(found);
    }
  }
  const int n = model.nv(), m = model.point(k_point).task.size();
  BatchResult out;
  out.samples = N;
  std::vector<std::pair<size_t, double*>> targets;
  std::vector<Eigen::Index> sizes;
  for (const Quantity* q : chosen) {
    std::vector<py::ssize_t> shape{N, dim(q->rows_kind, n, m)};
    if (q->cols_kind >= 0) shape.push_back(dim(q->cols_kind, n, m));
    py::array_t<double> a(shape);
    targets.emplace_back(static_cast<size_t>(q - kQuantities), a.mutable_data());
    sizes.push_back(shape[1] * (shape.size() > 2 ? shape[2] : 1));
    out.arrays[q->name] = a;
  }
  py::array_t<bool> singular(N);
  py::array_t<int> rank(N);
  py::array_t<double> cond(N), det(N);
  bool* singular_p = singular.mutable_data();
  int* rank_p = rank.mutable_data();
  double* cond_p = cond.mutable_data();
  double* det_p = det.mutable_data();

  int T = threads > 0 ? threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  T = static_cast<int>(std::max<long>(1, std::min<long>(T, N)));
  out.threads = T;
  std::vector<Failure> failures(static_cast<size_t>(T));
  auto work = [&](int t) {
    const long begin = N * t / T, end = N * (t + 1) / T;
    try {
      Data data(model);
      for (long k = begin; k < end; ++k) {
        try {
          compute(model, data, Q.row(k).transpose(), Qdot.row(k).transpose(), options);
        } catch (...) {
          failures[static_cast<size_t>(t)] = {k, std::current_exception()};
          return;
        }
        const OperationalSpaceModel& r = data.result(k_point);
        for (size_t i = 0; i < targets.size(); ++i) put(targets[i].first, r, targets[i].second + k * sizes[i], sizes[i]);
        singular_p[k] = r.singular;
        rank_p[k] = r.rank;
        cond_p[k] = r.cond_Lambda_inv;
        det_p[k] = r.det_JJT;
      }
    } catch (...) {
      failures[static_cast<size_t>(t)] = {begin, std::current_exception()};
    }
  };
  {
    py::gil_scoped_release release;
    std::vector<std::thread> pool;
    struct Joiner {  // every started thread is joined, also when starting another one fails
      std::vector<std::thread>& pool;
      ~Joiner() {
        for (std::thread& th : pool)
          if (th.joinable()) th.join();
      }
    } joiner{pool};
    try {
      for (int t = 1; t < T; ++t) pool.emplace_back(work, t);
    } catch (const std::system_error& e) {  // fewer threads than asked: the rest run here
      for (int t = static_cast<int>(pool.size()) + 1; t < T; ++t) work(t);
    }
    work(0);
  }
  const Failure* first = nullptr;
  for (const Failure& f : failures)
    if (f.error && (!first || f.sample < first->sample)) first = &f;
  if (first) {
    const std::string where = "sample " + std::to_string(first->sample) + " of " + std::to_string(N) + ": ";
    try {
      std::rethrow_exception(first->error);
    } catch (const BadInput& e) {
      throw BadInput(where + e.what());
    } catch (const Singular& e) {
      throw Singular(where + e.what());
    }
  }
  out.arrays["singular"] = singular;
  out.arrays["rank"] = rank;
  out.arrays["cond_Lambda_inv"] = cond;
  out.arrays["det_JJT"] = det;
  return out;
}

}  // namespace

void bindBatch(py::module_& m) {
  py::class_<BatchResult>(m, "BatchResult",
                          "Stacked results of Model.compute_batch: each quantity an array whose first axis is the\n"
                          "sample (A: (N, n, n), Lambda: (N, m, m), mu: (N, m), ...), plus singular, rank,\n"
                          "cond_Lambda_inv and det_JJT of shape (N,). Where singular[k] under the exact policy,\n"
                          "Lambda, Lambda_eigenvalues, Jbar, N_T, mu and p of sample k are NaN (absent); use\n"
                          "policy='truncate' or 'damp' for finite values everywhere.")
      .def("__getattr__", [](const BatchResult& b, const std::string& name) -> py::object {
        if (b.arrays.contains(name)) return b.arrays[py::str(name)];
        throw py::attribute_error("BatchResult has no quantity '" + name + "' (computed: " +
                                  std::string(py::str(py::list(b.arrays.attr("keys")()))) + ")");
      })
      .def("__getitem__", [](const BatchResult& b, const std::string& name) -> py::object {
        if (b.arrays.contains(name)) return b.arrays[py::str(name)];
        throw py::key_error(name);
      })
      .def("__contains__", [](const BatchResult& b, const std::string& name) { return b.arrays.contains(name); })
      .def("keys", [](const BatchResult& b) { return py::list(b.arrays.attr("keys")()); })
      .def("__dir__", [](const BatchResult& b) { return py::list(b.arrays.attr("keys")()); })
      .def("__len__", [](const BatchResult& b) { return b.samples; })
      .def_property_readonly("threads", [](const BatchResult& b) { return b.threads; }, "Threads used.")
      .def("__repr__", [](const BatchResult& b) {
        return "<opspace.BatchResult " + std::to_string(b.samples) + " samples: " +
               std::string(py::str(py::list(b.arrays.attr("keys")()))) + ">";
      });

  py::object model_cls = m.attr("Model");
  py::cpp_function fn(
      [](const PyModel& pm, const py::handle& Q, const py::handle& Qdot, int point, int threads, const std::string& policy,
         double relative_tolerance, const py::handle& quantities) {
        return computeBatch(pm, Q, Qdot, point, threads, policy, relative_tolerance, quantities);
      },
      py::name("compute_batch"), py::is_method(model_cls), py::sibling(py::getattr(model_cls, "compute_batch", py::none())),
      py::arg("Q"), py::arg("Qdot") = py::none(), py::kw_only(), py::arg("point") = 0, py::arg("threads") = 0,
      py::arg("policy") = "exact", py::arg("relative_tolerance") = 1e-8, py::arg("quantities") = py::none(),
      "The operational-space model at every row of Q (N x nq) and Qdot (N x nv; None: zeros): a BatchResult.\n"
      "threads: 0 for all cores; the numbers are the same for any count (each thread has its own Data).\n"
      "quantities: the names to stack (default all). The GIL is released while the threads run.");
  model_cls.attr("compute_batch") = fn;
}

}  // namespace opspace::python
