#pragma once
// The pickle subset torch.save uses (protocol 2, and the protocol 4 opcodes a
// newer pickler may emit), read into a tree of values without running anything:
// a GLOBAL is only a name, REDUCE of a callable we do not know is an opaque call.
// Two calls are understood because every checkpoint holds them:
//   torch._utils._rebuild_tensor_v2(storage, offset, size, stride, ...) -> Tensor
//   collections.OrderedDict() -> Dict (its items come by SETITEMS; BUILD state ignored)
// Storages arrive as persistent ids ('storage', torch.<T>Storage, key, location, numel).
// And a writer of the same subset for our exports.
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace mapfw::interop {

struct PyValue;
using PyRef = std::shared_ptr<PyValue>;

struct PyTensor {
  std::string storage_type;  // e.g. "FloatStorage"
  std::string key;           // the storage's entry: <archive>/data/<key>
  int64_t storage_numel = 0;
  int64_t offset = 0;        // in elements
  std::vector<int64_t> shape, stride;
  int64_t numel() const;
};

struct PyValue {
  enum class Kind { None, Bool, Int, Float, Str, Bytes, Tuple, List, Dict, Global, Call, Storage, Tensor, Opaque };
  Kind kind = Kind::None;
  bool b = false;
  int64_t i = 0;
  double f = 0;
  std::string s;                               // Str, Bytes, Global/Call ("module.name")
  std::vector<PyRef> items;                    // Tuple, List; Call's arguments
  std::vector<std::pair<PyRef, PyRef>> dict;   // Dict, in insertion order
  PyTensor tensor;                             // Storage (type, key, numel) and Tensor

  PyValue() = default;
  explicit PyValue(Kind k) : kind(k) {}
  ~PyValue();  // iterative: a deeply nested hostile pickle cannot overflow the stack
  PyValue(const PyValue&) = delete;
  PyValue& operator=(const PyValue&) = delete;

  // A Dict's value under a string key, or null.
  const PyValue* get(std::string_view key) const;
  // "dict", "int", "tensor", ... for messages.
  std::string type_name() const;
};

// Throws mapfw::InputError naming `source` and the byte offset on anything
// outside the subset or malformed.
PyRef read_pickle(std::string_view bytes, const std::string& source);

// Emits protocol-2 pickle opcodes as torch.save would for the same objects.
class PickleWriter {
 public:
  PickleWriter();
  void none();
  void boolean(bool v);
  void integer(int64_t v);
  void real(double v);
  void str(std::string_view s);
  void begin_dict(bool ordered);  // {} or collections.OrderedDict()
  void end_dict();                // the items emitted since begin_dict: key, value, key, value, ...
  void begin_list();
  void end_list();
  void begin_tuple();
  void end_tuple();
  // torch._utils._rebuild_tensor_v2 of a contiguous tensor over the whole storage `key`.
  void tensor(const std::string& storage_type, const std::string& key, const std::vector<int64_t>& shape);
  std::string finish();

 private:
  std::string out_;
};

}  // namespace mapfw::interop
