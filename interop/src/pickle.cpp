// Pickle reading and writing for torch checkpoints (pickle.hpp). Opcodes as
// documented in CPython's Lib/pickletools.py; the reader is a plain stack
// machine over a bounded buffer and never calls anything.
#include "mapfw/interop/pickle.hpp"

#include <bit>
#include <unordered_map>

#include "mapfw/core/byte_io.hpp"
#include "mapfw/core/errors.hpp"
#include "mapfw/core/foreign_text.hpp"

namespace mapfw::interop {

int64_t PyTensor::numel() const {
  int64_t n = 1;
  for (int64_t d : shape) n *= d;
  return n;
}

PyValue::~PyValue() {
  std::vector<PyRef> pending;
  auto take = [&](PyValue& v) {
    for (auto& x : v.items) pending.push_back(std::move(x));
    for (auto& [k, x] : v.dict) {
      pending.push_back(std::move(k));
      pending.push_back(std::move(x));
    }
    v.items.clear();
    v.dict.clear();
  };
  take(*this);
  while (!pending.empty()) {
    PyRef p = std::move(pending.back());
    pending.pop_back();
    if (p && p.use_count() == 1) take(*p);  // the last owner: unlink its children before it dies
  }
}

const PyValue* PyValue::get(std::string_view key) const {
  if (kind != Kind::Dict) return nullptr;
  for (const auto& [k, v] : dict)
    if (k && k->kind == Kind::Str && k->s == key) return v.get();
  return nullptr;
}

std::string PyValue::type_name() const {
  switch (kind) {
    case Kind::None: return "None";
    case Kind::Bool: return "bool";
    case Kind::Int: return "int";
    case Kind::Float: return "float";
    case Kind::Str: return "str";
    case Kind::Bytes: return "bytes";
    case Kind::Tuple: return "tuple";
    case Kind::List: return "list";
    case Kind::Dict: return "dict";
    case Kind::Global: return "global " + shown_name(s);  // names come from the file: escaped, cut short
    case Kind::Call: return "object " + shown_name(s) + "(...)";
    case Kind::Storage: return "storage";
    case Kind::Tensor: return "tensor";
    case Kind::Opaque: return "object";
  }
  return "?";
}

namespace {

PyRef make(PyValue::Kind k) { return std::make_shared<PyValue>(k); }

// Values no opcode can change, shared instead of made once per opcode: a file of one-byte
// `N` or `K` opcodes then costs a pointer per byte, not a whole PyValue.
const PyRef& none_value() {
  static const PyRef v = make(PyValue::Kind::None);
  return v;
}
const PyRef& bool_value(bool b) {
  static const PyRef t = [] {
    auto v = make(PyValue::Kind::Bool);
    v->b = true;
    return v;
  }();
  static const PyRef f = make(PyValue::Kind::Bool);
  return b ? t : f;
}
const PyRef& empty_tuple() {
  static const PyRef v = make(PyValue::Kind::Tuple);
  return v;
}
const PyRef& small_int(uint8_t i) {
  static const std::vector<PyRef> ints = [] {
    std::vector<PyRef> v;
    for (int k = 0; k < 256; ++k) {
      v.push_back(make(PyValue::Kind::Int));
      v.back()->i = k;
    }
    return v;
  }();
  return ints[i];
}

// How many values one input may make, hold on its stack or store in its memo: a quarter
// of its bytes plus a margin. Every opcode that makes a value costs at least one byte; a
// torch.save pickle spends about five bytes per value (its keys, names and tuples), so the
// bound is far above what a real checkpoint needs and keeps a hostile one's memory in
// proportion to its size.
size_t value_budget(size_t bytes) { return 1024 + bytes / 4; }

class Reader {
 public:
  Reader(std::string_view b, const std::string& source) : b_(b), source_(source), budget_(value_budget(b.size())) {}
  // A parse that did not finish may have left containers that hold themselves (a list
  // appended to itself): unlinking every container frees them whatever they refer to.
  ~Reader() {
    if (finished_) return;
    for (const auto& weak : containers_)
      if (PyRef c = weak.lock()) {
        c->items.clear();
        c->dict.clear();
      }
  }

  PyRef run() {
    while (true) {
      const size_t at = pos_;
      const uint8_t op = byte();
      switch (op) {
        case 0x80: byte(); break;          // PROTO
        case 0x95: bytes(8); break;        // FRAME
        case '.':                          // STOP
          if (stack_.size() != 1 || !marks_.empty()) fail(at, "STOP with " + std::to_string(stack_.size()) + " values on the stack");
          if (has_cycle()) fail(at, "a container that holds itself (torch.save writes none)");
          finished_ = true;
          return stack_.back();
        case '(':                                          // MARK
          if (marks_.size() >= budget_) fail(at, "more than " + std::to_string(budget_) + " open MARKs");
          marks_.push_back(stack_.size());
          break;
        case '0': pop(at); break;                          // POP
        case '1': pop_mark(at); break;                     // POP_MARK
        case '2': push(top(at)); break;                    // DUP
        case 'N': push(none_value()); break;
        case 0x88: push(boolean(true)); break;
        case 0x89: push(boolean(false)); break;
        case 'J': push(integer(static_cast<int32_t>(le<uint32_t>()))); break;  // BININT
        case 'K': push(small_int(byte())); break;                               // BININT1
        case 'M': push(integer(le<uint16_t>())); break;                         // BININT2
        case 0x8a: push(long_int(byte(), at)); break;                           // LONG1
        case 0x8b: push(long_int(le<uint32_t>(), at)); break;                   // LONG4
        case 'G': {                                                             // BINFLOAT, big-endian
          uint64_t u = 0;
          for (char c : bytes(8)) u = u << 8 | static_cast<uint8_t>(c);
          auto v = fresh(PyValue::Kind::Float);
          v->f = std::bit_cast<double>(u);
          push(v);
          break;
        }
        case 'X': push(text(PyValue::Kind::Str, le<uint32_t>())); break;   // BINUNICODE
        case 0x8c: push(text(PyValue::Kind::Str, byte())); break;         // SHORT_BINUNICODE
        case 0x8d: push(text(PyValue::Kind::Str, le<uint64_t>())); break; // BINUNICODE8
        case 'T': push(text(PyValue::Kind::Str, le<uint32_t>())); break;   // BINSTRING
        case 'U': push(text(PyValue::Kind::Str, byte())); break;          // SHORT_BINSTRING
        case 'B': push(text(PyValue::Kind::Bytes, le<uint32_t>())); break; // BINBYTES
        case 'C': push(text(PyValue::Kind::Bytes, byte())); break;        // SHORT_BINBYTES
        case 0x8e: push(text(PyValue::Kind::Bytes, le<uint64_t>())); break; // BINBYTES8
        case ')': push(empty_tuple()); break;                              // EMPTY_TUPLE
        case 't': push(sequence(PyValue::Kind::Tuple, pop_mark(at))); break;
        case 0x85: case 0x86: case 0x87: {                                 // TUPLE1..3
          const size_t n = op - 0x84u;
          if (stack_.size() < n + floor()) fail(at, "TUPLE" + std::to_string(n) + " on a short stack");
          std::vector<PyRef> v(stack_.end() - static_cast<long>(n), stack_.end());
          stack_.resize(stack_.size() - n);
          push(sequence(PyValue::Kind::Tuple, std::move(v)));
          break;
        }
        case ']': push(fresh(PyValue::Kind::List)); break;  // EMPTY_LIST
        case 'l': push(sequence(PyValue::Kind::List, pop_mark(at))); break;  // LIST
        case 0x8f: push(fresh(PyValue::Kind::List)); break;  // EMPTY_SET (read as a list)
        case 'a': {                                         // APPEND
          PyRef v = pop(at);
          PyValue& list = container(at, PyValue::Kind::List);
          list.items.push_back(std::move(v));
          break;
        }
        case 'e': case 0x90: {                              // APPENDS, ADDITEMS
          auto v = pop_mark(at);
          PyValue& list = container(at, PyValue::Kind::List);
          for (auto& x : v) list.items.push_back(std::move(x));
          break;
        }
        case 0x91: push(sequence(PyValue::Kind::List, pop_mark(at))); break;  // FROZENSET
        case '}': push(fresh(PyValue::Kind::Dict)); break;  // EMPTY_DICT
        case 'd': {                                         // DICT
          auto v = pop_mark(at);
          auto d = fresh(PyValue::Kind::Dict);
          pairs(at, *d, std::move(v));
          push(d);
          break;
        }
        case 's': {                                         // SETITEM
          PyRef v = pop(at), k = pop(at);
          container(at, PyValue::Kind::Dict).dict.emplace_back(std::move(k), std::move(v));
          break;
        }
        case 'u': {                                         // SETITEMS
          auto v = pop_mark(at);
          pairs(at, container(at, PyValue::Kind::Dict), std::move(v));
          break;
        }
        case 'c': {                                         // GLOBAL "module\nname\n"
          std::string module = line(at), name = line(at);
          push(global(module + "." + name));
          break;
        }
        case 0x93: {                                        // STACK_GLOBAL
          PyRef name = pop(at), module = pop(at);
          if (name->kind != PyValue::Kind::Str || module->kind != PyValue::Kind::Str) fail(at, "STACK_GLOBAL of non-strings");
          push(global(module->s + "." + name->s));
          break;
        }
        case 'R': {                                         // REDUCE
          PyRef args = pop(at), callable = pop(at);
          push(reduce(at, *callable, *args));
          break;
        }
        case 0x81: {                                        // NEWOBJ
          PyRef args = pop(at), cls = pop(at);
          push(reduce(at, *cls, *args));
          break;
        }
        case 'b': pop(at); top(at); break;                  // BUILD: the state is not needed
        case 'Q': push(persistent(at, pop(at))); break;     // BINPERSID
        case 'q': put_memo(at, byte()); break;              // BINPUT
        case 'r': put_memo(at, le<uint32_t>()); break;      // LONG_BINPUT
        case 0x94: put_memo(at, static_cast<uint32_t>(memo_.size())); break;  // MEMOIZE
        case 'h': push(memo(at, byte())); break;            // BINGET
        case 'j': push(memo(at, le<uint32_t>())); break;    // LONG_BINGET
        default: {
          char hex[8];
          std::snprintf(hex, sizeof hex, "0x%02x", op);
          fail(at, std::string("pickle opcode ") + hex + " is outside the subset torch.save writes");
        }
      }
    }
  }

 private:
  [[noreturn]] void fail(size_t at, const std::string& what) const {
    throw InputError(source_, 0, "not a checkpoint: pickle byte " + std::to_string(at) + ": " + what);
  }
  uint8_t byte() {
    if (pos_ >= b_.size()) fail(pos_, "truncated (no STOP)");
    return static_cast<uint8_t>(b_[pos_++]);
  }
  std::string_view bytes(uint64_t n) {
    if (n > b_.size() - pos_) fail(pos_, "a length of " + std::to_string(n) + " runs past the end");
    auto v = b_.substr(pos_, n);
    pos_ += n;
    return v;
  }
  template <class T>
  T le() {
    return load_le<T>(bytes(sizeof(T)).data());
  }
  std::string line(size_t at) {
    const size_t end = b_.find('\n', pos_);
    if (end == std::string_view::npos || end - pos_ > 256) fail(at, "GLOBAL name without an end of line");
    std::string s(b_.substr(pos_, end - pos_));
    pos_ = end + 1;
    return s;
  }
  size_t floor() const { return marks_.empty() ? 0 : marks_.back(); }
  void push(PyRef v) {
    if (stack_.size() >= budget_)
      fail(pos_, "more than " + std::to_string(budget_) + " values on the stack (the bound for " +
                     std::to_string(b_.size()) + " bytes of pickle)");
    stack_.push_back(std::move(v));
  }
  // A new value, counted against the budget; containers are also remembered for ~Reader.
  PyRef fresh(PyValue::Kind kind) {
    if (++made_ > budget_)
      fail(pos_, "more than " + std::to_string(budget_) + " values (the bound for " + std::to_string(b_.size()) +
                     " bytes of pickle)");
    PyRef v = make(kind);
    if (kind == PyValue::Kind::List || kind == PyValue::Kind::Dict || kind == PyValue::Kind::Tuple)
      containers_.push_back(v);
    return v;
  }
  void put_memo(size_t at, uint32_t key) {
    PyRef v = top(at);
    auto [it, added] = memo_.try_emplace(key, v);
    if (!added) {
      it->second = std::move(v);
    } else if (memo_.size() > budget_) {
      fail(at, "more than " + std::to_string(budget_) + " memo entries (the bound for " + std::to_string(b_.size()) +
                   " bytes of pickle)");
    }
  }
  // Whether some container reaches itself: one depth-first walk over every container made,
  // each visited once (work in proportion to the values and links, so to the input).
  bool has_cycle() const {
    enum : uint8_t { kOpen = 1, kDone = 2 };
    std::unordered_map<const PyValue*, uint8_t> state;
    std::vector<std::pair<const PyValue*, size_t>> path;  // node, next child
    auto child = [](const PyValue* v, size_t k) -> const PyValue* {
      if (k < v->items.size()) return v->items[k].get();
      k -= v->items.size();
      if (k < 2 * v->dict.size()) return (k % 2 ? v->dict[k / 2].second : v->dict[k / 2].first).get();
      return nullptr;
    };
    auto children = [](const PyValue* v) { return v->items.size() + 2 * v->dict.size(); };
    for (const auto& weak : containers_) {
      const PyRef root = weak.lock();
      if (!root || state.count(root.get())) continue;
      state[root.get()] = kOpen;
      path.emplace_back(root.get(), 0);
      while (!path.empty()) {
        auto& [node, next] = path.back();
        if (next == children(node)) {
          state[node] = kDone;
          path.pop_back();
          continue;
        }
        const PyValue* c = child(node, next++);
        if (!c || (c->items.empty() && c->dict.empty())) continue;
        uint8_t& st = state[c];
        if (st == kOpen) return true;
        if (st == kDone) continue;
        st = kOpen;
        path.emplace_back(c, 0);
      }
    }
    return false;
  }
  PyRef top(size_t at) {
    if (stack_.size() <= floor()) fail(at, "empty stack");
    return stack_.back();
  }
  PyRef pop(size_t at) {
    PyRef v = top(at);
    stack_.pop_back();
    return v;
  }
  std::vector<PyRef> pop_mark(size_t at) {
    if (marks_.empty()) fail(at, "no MARK");
    const size_t m = marks_.back();
    marks_.pop_back();
    std::vector<PyRef> v(stack_.begin() + static_cast<long>(m), stack_.end());
    stack_.resize(m);
    return v;
  }
  PyValue& container(size_t at, PyValue::Kind kind) {
    PyRef c = top(at);
    if (c->kind != kind) fail(at, "adding items to a " + c->type_name());
    return *c;
  }
  void pairs(size_t at, PyValue& d, std::vector<PyRef> v) {
    if (v.size() % 2) fail(at, "an odd number of dict items");
    for (size_t k = 0; k < v.size(); k += 2) d.dict.emplace_back(std::move(v[k]), std::move(v[k + 1]));
  }
  PyRef memo(size_t at, uint32_t key) {
    auto it = memo_.find(key);
    if (it == memo_.end()) fail(at, "memo " + std::to_string(key) + " was never stored");
    return it->second;
  }
  static PyRef boolean(bool v) { return bool_value(v); }
  PyRef integer(int64_t v) {
    if (v >= 0 && v < 256) return small_int(static_cast<uint8_t>(v));
    auto r = fresh(PyValue::Kind::Int);
    r->i = v;
    return r;
  }
  PyRef long_int(uint64_t n, size_t at) {
    const auto d = bytes(n);
    if (n > 8) return fresh(PyValue::Kind::Opaque);  // beyond 64 bits: kept only as "some number"
    uint64_t u = load_le_n(d.data(), n);
    if (n > 0 && n < 8 && (static_cast<uint8_t>(d[n - 1]) & 0x80)) u |= ~uint64_t{0} << (8 * n);  // sign-extend
    return integer(static_cast<int64_t>(u));
  }
  PyRef text(PyValue::Kind kind, uint64_t n) {
    auto r = fresh(kind);
    r->s = std::string(bytes(n));
    return r;
  }
  PyRef sequence(PyValue::Kind kind, std::vector<PyRef> v) {
    auto r = fresh(kind);
    r->items = std::move(v);
    return r;
  }
  PyRef global(std::string name) {
    auto r = fresh(PyValue::Kind::Global);
    r->s = std::move(name);
    return r;
  }
  PyRef persistent(size_t at, const PyRef& pid) {
    // ('storage', torch.FloatStorage, '0', 'cpu', numel)
    const auto& t = pid->items;
    if (pid->kind != PyValue::Kind::Tuple || t.size() < 5 || t[0]->kind != PyValue::Kind::Str || t[0]->s != "storage" ||
        t[1]->kind != PyValue::Kind::Global || t[2]->kind != PyValue::Kind::Str || t[4]->kind != PyValue::Kind::Int)
      fail(at, "a persistent id that is not a torch storage");
    auto r = fresh(PyValue::Kind::Storage);
    const std::string& type = t[1]->s;
    r->tensor.storage_type = type.starts_with("torch.") ? type.substr(6) : type;
    r->tensor.key = t[2]->s;
    r->tensor.storage_numel = t[4]->i;
    if (r->tensor.storage_numel < 0) fail(at, "a storage of negative size");
    return r;
  }
  static bool int_tuple(const PyValue& v, std::vector<int64_t>& out) {
    if (v.kind != PyValue::Kind::Tuple) return false;
    for (const auto& x : v.items) {
      if (x->kind != PyValue::Kind::Int || x->i < 0) return false;
      out.push_back(x->i);
    }
    return true;
  }
  PyRef reduce(size_t at, const PyValue& callable, const PyValue& args) {
    const std::string name = callable.kind == PyValue::Kind::Global ? callable.s : "";
    if (args.kind != PyValue::Kind::Tuple) fail(at, "REDUCE with arguments that are not a tuple");
    const auto& a = args.items;
    if (name == "collections.OrderedDict" && a.empty()) return fresh(PyValue::Kind::Dict);
    if (name == "torch._utils._rebuild_tensor_v2") {
      auto r = fresh(PyValue::Kind::Tensor);
      if (a.size() < 4 || a[0]->kind != PyValue::Kind::Storage || a[1]->kind != PyValue::Kind::Int || a[1]->i < 0 ||
          !int_tuple(*a[2], r->tensor.shape) || !int_tuple(*a[3], r->tensor.stride) ||
          r->tensor.shape.size() != r->tensor.stride.size() || r->tensor.shape.size() > 8)
        fail(at, "a _rebuild_tensor_v2 call with arguments other than (storage, offset, size, stride, ...)");
      const PyTensor& s = a[0]->tensor;
      r->tensor.storage_type = s.storage_type;
      r->tensor.key = s.key;
      r->tensor.storage_numel = s.storage_numel;
      r->tensor.offset = a[1]->i;
      return r;
    }
    if (name == "torch._utils._rebuild_parameter" && !a.empty() && a[0]->kind == PyValue::Kind::Tensor) return a[0];
    auto r = fresh(PyValue::Kind::Call);
    r->s = name.empty() ? callable.type_name() : name;
    return r;
  }

  std::string_view b_;
  const std::string& source_;
  size_t pos_ = 0;
  std::vector<PyRef> stack_;
  std::vector<size_t> marks_;
  std::unordered_map<uint32_t, PyRef> memo_;
  size_t budget_;     // values, stack entries and memo entries this input may have
  size_t made_ = 0;   // values made so far
  std::vector<std::weak_ptr<PyValue>> containers_;
  bool finished_ = false;
};

}  // namespace

PyRef read_pickle(std::string_view bytes, const std::string& source) { return Reader(bytes, source).run(); }

// ---- writer --------------------------------------------------------------------

PickleWriter::PickleWriter() { out_ = "\x80\x02"; }

void PickleWriter::none() { out_ += 'N'; }
void PickleWriter::boolean(bool v) { out_ += static_cast<char>(v ? 0x88 : 0x89); }

void PickleWriter::integer(int64_t v) {
  if (v >= 0 && v < 256) {
    out_ += 'K';
    out_ += static_cast<char>(v);
  } else if (v >= INT32_MIN && v <= INT32_MAX) {
    out_ += 'J';
    ByteWriter(out_).put<int32_t>(static_cast<int32_t>(v));
  } else {
    out_ += static_cast<char>(0x8a);
    out_ += static_cast<char>(8);
    ByteWriter(out_).put<int64_t>(v);
  }
}

void PickleWriter::real(double v) {
  out_ += 'G';
  const uint64_t u = std::bit_cast<uint64_t>(v);
  for (int k = 7; k >= 0; --k) out_ += static_cast<char>(u >> (8 * k));
}

void PickleWriter::str(std::string_view s) {
  out_ += 'X';
  ByteWriter(out_).put<uint32_t>(static_cast<uint32_t>(s.size()));
  out_ += s;
}

void PickleWriter::begin_dict(bool ordered) {
  out_ += ordered ? "ccollections\nOrderedDict\n)R" : "}";
  out_ += '(';
}
void PickleWriter::end_dict() { out_ += 'u'; }
void PickleWriter::begin_list() { out_ += "]("; }
void PickleWriter::end_list() { out_ += 'e'; }
void PickleWriter::begin_tuple() { out_ += '('; }
void PickleWriter::end_tuple() { out_ += 't'; }

void PickleWriter::tensor(const std::string& storage_type, const std::string& key, const std::vector<int64_t>& shape) {
  std::vector<int64_t> stride(shape.size(), 1);
  for (size_t k = shape.size(); k-- > 1;) stride[k - 1] = stride[k] * shape[k];
  int64_t numel = 1;
  for (int64_t d : shape) numel *= d;
  out_ += "ctorch._utils\n_rebuild_tensor_v2\n(";
  begin_tuple();  // the persistent id
  str("storage");
  out_ += "ctorch\n" + storage_type + "\n";
  str(key);
  str("cpu");
  integer(numel);
  end_tuple();
  out_ += 'Q';
  integer(0);
  begin_tuple();
  for (int64_t d : shape) integer(d);
  end_tuple();
  begin_tuple();
  for (int64_t s : stride) integer(s);
  end_tuple();
  boolean(false);
  out_ += "ccollections\nOrderedDict\n)R";  // backward hooks
  out_ += "tR";
}

std::string PickleWriter::finish() {
  out_ += '.';
  return std::move(out_);
}

}  // namespace mapfw::interop
