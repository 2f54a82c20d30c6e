#pragma once
// What every binding file of the `mapfw` Python module shares: the map object the
// bindings pass around (a core MapSpec with the one distance cache that its solver
// calls, simulators and tokenizers share), numpy conversions of cells, and moving a
// C++ vector into a numpy array without a copy.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "mapfw/core/distance.hpp"
#include "mapfw/core/instance.hpp"
#include "mapfw/core/map_spec.hpp"

namespace mapfw::python {

namespace py = pybind11;

// `f()` with the GIL released, for a blocking call into C++ that touches no Python object
// (an RPC, a solve); its C++ value is returned once the GIL is held again.
template <class F>
auto without_gil(F&& f) {
  py::gil_scoped_release release;
  return f();
}

// A map as Python holds it. Immutable once made; shared by everything built on it.
class Map {
 public:
  explicit Map(MapSpec spec) : spec_(std::move(spec)) {}
  const MapSpec& spec() const { return spec_; }
  const Grid& grid() const { return spec_.grid; }
  // The map's distance tables (lazy per goal), made at the first use.
  std::shared_ptr<DistanceCache> distances() const;

 private:
  MapSpec spec_;
  mutable std::once_flag once_;
  mutable std::shared_ptr<DistanceCache> distances_;
};
using MapPtr = std::shared_ptr<Map>;

// (n, 2) int32 array of (row, col) from cells.
py::array_t<int32_t> cells_to_array(const Grid& grid, const std::vector<CellId>& cells);
// Cells from an (n, 2) array-like of integer (row, col); `what` names the argument in errors.
// Refuses other shapes, non-integer dtypes and cells off the map (ValueError naming `what`).
std::vector<CellId> cells_from_array(const Grid& grid, const py::handle& value, const std::string& what);
// An instance from starts and goals, checked as a scenario is (core's check_instance): free
// cells, distinct starts and goals, each goal reachable; errors name `what`.
Instance instance_from_arrays(const Grid& grid, const py::handle& starts, const py::handle& goals,
                              const std::string& what);
// A 1-d array of integers 0..4, one per agent (the joint action).
std::vector<Action> actions_from_array(const py::handle& value, size_t agents, const std::string& what);
// A C-contiguous uint8 view of a token array (n, 256): int8 or uint8, ids < 67.
// `holder` keeps the converted array alive; throws ValueError naming `what`.
std::pair<const uint8_t*, size_t> tokens_view(const py::handle& value, py::object& holder, const std::string& what);

// A numpy array over a vector's storage, the vector moved into the array's owner (no copy).
template <class T, class Out = T>
py::array_t<Out> to_numpy(std::vector<T>&& data, std::vector<py::ssize_t> shape) {
  static_assert(sizeof(T) == sizeof(Out));
  auto* owned = new std::vector<T>(std::move(data));
  py::capsule owner(owned, [](void* p) { delete static_cast<std::vector<T>*>(p); });
  return py::array_t<Out>(std::move(shape), reinterpret_cast<const Out*>(owned->data()), owner);
}

void bind_maps(py::module_& m);
void bind_env(py::module_& m);
void bind_solve(py::module_& m);
void bind_tokens(py::module_& m);
void bind_model(py::module_& m);
void bind_eval(py::module_& m);
void bind_service(py::module_& m);

}  // namespace mapfw::python
