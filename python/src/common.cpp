#include "common.hpp"

#include <algorithm>

#include "mapfw/core/errors.hpp"
#include "mapfw/tokens/vocab.hpp"

namespace mapfw::python {

std::shared_ptr<DistanceCache> Map::distances() const {
  std::call_once(once_, [this] { distances_ = std::make_shared<DistanceCache>(spec_.grid); });
  return distances_;
}

py::array_t<int32_t> cells_to_array(const Grid& grid, const std::vector<CellId>& cells) {
  std::vector<int32_t> rc(cells.size() * 2);
  for (size_t i = 0; i < cells.size(); ++i) {
    const Cell c = grid.cell(cells[i]);
    rc[2 * i] = c.row;
    rc[2 * i + 1] = c.col;
  }
  return to_numpy(std::move(rc), {static_cast<py::ssize_t>(cells.size()), 2});
}

namespace {

// "(2, 255)": an array's shape as Python prints it.
std::string shape_of(const py::array& arr) {
  std::string out = "(";
  for (py::ssize_t d = 0; d < arr.ndim(); ++d) out += (d ? ", " : "") + std::to_string(arr.shape(d));
  return out + (arr.ndim() == 1 ? ",)" : ")");
}

// An integer numpy array of `value` (no silent truncation of floats or bools).
py::array_t<int64_t, py::array::c_style | py::array::forcecast> integer_array(const py::handle& value,
                                                                               const std::string& what) {
  py::array arr = py::array::ensure(value);
  if (!arr) throw py::value_error(what + ": expected an array of integers");
  const char kind = arr.dtype().kind();
  if (arr.size() > 0 && kind != 'i' && kind != 'u')
    throw py::value_error(what + ": expected integers, got an array of dtype " + py::str(arr.dtype()).cast<std::string>());
  return py::array_t<int64_t, py::array::c_style | py::array::forcecast>::ensure(arr);
}

}  // namespace

std::vector<CellId> cells_from_array(const Grid& grid, const py::handle& value, const std::string& what) {
  auto arr = integer_array(value, what);
  if (arr.ndim() != 2 || arr.shape(1) != 2) {
    if (!(arr.ndim() == 1 && arr.shape(0) == 0))
      throw py::value_error(what + ": expected shape (agents, 2) of (row, col), got " +
                            shape_of(arr));
    return {};
  }
  std::vector<CellId> cells(static_cast<size_t>(arr.shape(0)));
  const int64_t* p = arr.data();
  for (size_t i = 0; i < cells.size(); ++i) {
    const int64_t r = p[2 * i], c = p[2 * i + 1];
    if (r < 0 || c < 0 || r >= grid.rows() || c >= grid.cols())
      throw py::value_error(what + "[" + std::to_string(i) + "]: (" + std::to_string(r) + ", " + std::to_string(c) +
                            ") is off the " + std::to_string(grid.rows()) + "x" + std::to_string(grid.cols()) + " map");
    cells[i] = grid.id(static_cast<int>(r), static_cast<int>(c));
  }
  return cells;
}

Instance instance_from_arrays(const Grid& grid, const py::handle& starts, const py::handle& goals,
                              const std::string& what) {
  Instance inst;
  inst.starts = cells_from_array(grid, starts, "starts");
  inst.goals = cells_from_array(grid, goals, "goals");
  if (inst.starts.size() != inst.goals.size())
    throw py::value_error(what + ": " + std::to_string(inst.starts.size()) + " starts but " +
                          std::to_string(inst.goals.size()) + " goals");
  if (inst.starts.empty()) throw py::value_error(what + ": no agents");
  check_instance(grid, inst, what);
  return inst;
}

std::vector<Action> actions_from_array(const py::handle& value, size_t agents, const std::string& what) {
  auto arr = integer_array(value, what);
  if (arr.ndim() != 1 || static_cast<size_t>(arr.shape(0)) != agents)
    throw py::value_error(what + ": expected one action per agent (" + std::to_string(agents) + "), got shape " +
                          shape_of(arr));
  std::vector<Action> actions(agents);
  for (size_t i = 0; i < agents; ++i) {
    const int64_t a = arr.data()[i];
    if (a < 0 || a >= kNumActions)
      throw py::value_error(what + "[" + std::to_string(i) + "]: " + std::to_string(a) +
                            " is not an action (0 wait, 1 up, 2 down, 3 left, 4 right)");
    actions[i] = static_cast<Action>(a);
  }
  return actions;
}

std::pair<const uint8_t*, size_t> tokens_view(const py::handle& value, py::object& holder, const std::string& what) {
  py::array arr = py::array::ensure(value);
  if (!arr) throw py::value_error(what + ": expected an array of token ids");
  const char kind = arr.dtype().kind();
  if (kind != 'i' && kind != 'u') throw py::value_error(what + ": expected integer token ids, got dtype " +
                                                        py::str(arr.dtype()).cast<std::string>());
  if (arr.ndim() == 1 && arr.shape(0) == tokens::kSeqLen) arr = arr.attr("reshape")(1, tokens::kSeqLen);
  if (arr.ndim() != 2 || arr.shape(1) != tokens::kSeqLen)
    throw py::value_error(what + ": expected shape (n, 256), got " +
                          shape_of(arr));
  const size_t n = static_cast<size_t>(arr.shape(0));
  // One byte per token: int8/uint8 C-contiguous arrays are read in place, others converted once.
  if (arr.itemsize() == 1 && (arr.flags() & py::array::c_style)) {
    holder = arr;
  } else {
    auto wide = py::array_t<int64_t, py::array::c_style | py::array::forcecast>::ensure(arr);
    py::array_t<uint8_t> narrow({static_cast<py::ssize_t>(n), static_cast<py::ssize_t>(tokens::kSeqLen)});
    const int64_t* src = wide.data();
    uint8_t* dst = narrow.mutable_data();
    for (size_t i = 0; i < n * tokens::kSeqLen; ++i) {
      if (src[i] < 0 || src[i] >= tokens::kVocabSize)
        throw py::value_error(what + "[" + std::to_string(i / tokens::kSeqLen) + ", " + std::to_string(i % tokens::kSeqLen) +
                              "]: " + std::to_string(src[i]) + " is not a token id (0..66)");
      dst[i] = static_cast<uint8_t>(src[i]);
    }
    holder = narrow;
  }
  const auto* data = static_cast<const uint8_t*>(py::array(holder).data());
  const bool is_signed = py::array(holder).dtype().kind() == 'i';
  for (size_t i = 0; i < n * tokens::kSeqLen; ++i)
    if (data[i] >= tokens::kVocabSize) {
      const int v = is_signed ? static_cast<int>(static_cast<int8_t>(data[i])) : static_cast<int>(data[i]);
      throw py::value_error(what + "[" + std::to_string(i / tokens::kSeqLen) + ", " + std::to_string(i % tokens::kSeqLen) +
                            "]: " + std::to_string(v) + " is not a token id (0..66)");
    }
  return {data, n};
}

}  // namespace mapfw::python
