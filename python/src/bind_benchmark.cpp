// The C++ baselines the Python benchmark (python/benchmarks/bench_python.py) measures the
// module against in the same run: compute() in a C++ loop, and the batch without Python (each
// thread its own Data, nothing stacked). Private (underscored): not part of the API.
#include <chrono>
#include <thread>

#include "bind.hpp"

namespace opspace::python {

void bindBenchmark(py::module_& m) {
  m.def("_benchmark_compute",
        [](const PyModel& pm, const py::handle& q_in, const py::handle& qdot_in, long iterations) {
          const Eigen::VectorXd q = qArg(pm.model, q_in), qdot = qdotArg(pm.model, qdot_in);
          Data data(pm.model);
          py::gil_scoped_release release;
          const auto t0 = std::chrono::steady_clock::now();
          for (long i = 0; i < iterations; ++i) compute(pm.model, data, q, qdot);
          return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / static_cast<double>(iterations);
        },
        py::arg("model"), py::arg("q"), py::arg("qdot"), py::arg("iterations"),
        "Seconds per compute() call in a C++ loop (one Data).");
  m.def("_benchmark_noop", [](const PyModel&, PyData&, const py::handle&, const py::handle&) {},
        "pybind11's own cost of a call with compute()'s argument types (the floor of any binding).");
  m.def("_benchmark_batch",
        [](const PyModel& pm, const py::handle& Q_in, int threads, bool store) {
          const Eigen::MatrixXd Q = matrixArg(Q_in, "Q", -1, pm.model.nq());
          const Eigen::VectorXd qdot = Eigen::VectorXd::Zero(pm.model.nv());
          const long N = Q.rows();
          const int T = std::max(1, threads);
          const std::vector<Eigen::Index> sizes = stackedSizes(pm.model.nv(), pm.model.point(0).task.size());
          if (T > 256) throw BadInput("threads must be <= 256");
          py::gil_scoped_release release;
          const auto t0 = std::chrono::steady_clock::now();
          std::vector<std::vector<double>> out;
          if (store)
            for (Eigen::Index size : sizes) out.emplace_back(static_cast<size_t>(N * size));
          std::vector<std::thread> pool;
          std::vector<std::exception_ptr> errors(static_cast<size_t>(T));
          for (int t = 0; t < T; ++t)
            pool.emplace_back([&, t] {
              try {
                Data data(pm.model);
                for (long k = N * t / T; k < N * (t + 1) / T; ++k) {
                  compute(pm.model, data, Q.row(k).transpose(), qdot);
                  for (size_t i = 0; i < out.size(); ++i) put(i, data.result(0), out[i].data() + k * sizes[i], sizes[i]);
                }
              } catch (...) {
                errors[static_cast<size_t>(t)] = std::current_exception();
              }
            });
          for (std::thread& th : pool) th.join();
          for (const std::exception_ptr& e : errors)
            if (e) std::rethrow_exception(e);
          return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        },
        py::arg("model"), py::arg("Q"), py::arg("threads"), py::arg("store"),
        "Seconds for compute() at every row of Q on C++ threads; with `store`, every quantity also copied\n"
        "into C++ arrays as compute_batch stacks them (the baseline of compute_batch).");
}

}  // namespace opspace::python
