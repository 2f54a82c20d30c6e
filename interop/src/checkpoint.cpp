// Checkpoint import and export (checkpoint.hpp). The model layer's tensor table
// (mapfw/model/tensor_table.hpp) names every tensor in both formats; the import
// and the export walk it (tensor_entries). The release's world attention pairs
// RoPE dimensions (2i, 2i+1) where we pair (i, i + hd/2), so its q and k rows
// are permuted head by head (an exact reordering: q.k is unchanged).
#include "mapfw/interop/checkpoint.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <map>
#include <set>
#include <stdexcept>

#include "mapfw/core/errors.hpp"
#include "mapfw/core/foreign_text.hpp"
#include "mapfw/core/json_string.hpp"
#include "mapfw/interop/torch_file.hpp"
#include "mapfw/model/tensor_table.hpp"

namespace mapfw::interop {

namespace {

using model::ModelConfig;
using model::Naming;
using model::TensorId;
using model::Weights;
using Shape = std::vector<int64_t>;

constexpr const char* kCompilePrefix = "_orig_mod.";
constexpr int kVocab = 67, kBlock = 256;

// One tensor of a format: its name in the checkpoint, ours ("" for a buffer we
// do not store: optional, torch may or may not save it) and its table row.
struct Mapping {
  std::string source, target;
  Shape shape;
  const model::TensorRow* row;
  bool optional() const { return target.empty(); }
  bool rope_rows() const { return row->release_rope_rows; }
};

Naming naming_of(CheckpointFormat f) { return f == CheckpointFormat::MapfGpt ? Naming::MapfGpt : Naming::Release; }

// A format's tensors for `c`, in the checkpoint's order (the model layer's table).
std::vector<Mapping> format_table(const ModelConfig& c, CheckpointFormat format) {
  std::vector<Mapping> m;
  for (model::TensorEntry& e : model::tensor_entries(c, naming_of(format))) {
    const bool stored = e.row->names[static_cast<size_t>(Naming::Mapfw)] != nullptr;
    m.push_back({std::move(e.name), stored ? model::tensor_name(e.row->id, e.block) : std::string(), std::move(e.shape), e.row});
  }
  return m;
}

// The release's RoPE pairs -> ours, for the rows of a [3D, ...] qkv tensor.
// to_ours: row r of ours = row perm[r] of theirs; the inverse for export.
std::vector<int64_t> rope_row_order(int d, int heads) {
  const int hd = d / heads;
  std::vector<int64_t> perm(3 * static_cast<size_t>(d));
  for (int r = 0; r < 3 * d; ++r) perm[r] = r;
  for (int block = 0; block < 2; ++block)  // q, k (v untouched)
    for (int h = 0; h < heads; ++h)
      for (int i = 0; i < hd / 2; ++i) {
        const int base = block * d + h * hd;
        perm[base + i] = base + 2 * i;
        perm[base + hd / 2 + i] = base + 2 * i + 1;
      }
  return perm;
}

std::vector<float> reorder_rows(const std::vector<float>& in, const std::vector<int64_t>& perm, bool inverse) {
  const size_t rows = perm.size(), width = in.size() / rows;
  std::vector<float> out(in.size());
  for (size_t r = 0; r < rows; ++r) {
    const size_t from = inverse ? r : static_cast<size_t>(perm[r]), to = inverse ? static_cast<size_t>(perm[r]) : r;
    std::copy_n(in.begin() + static_cast<long>(from * width), width, out.begin() + static_cast<long>(to * width));
  }
  return out;
}

// The state dict's tensors by name (the torch.compile prefix removed).
struct State {
  std::map<std::string, const PyTensor*> tensors;
  std::vector<std::string> order;  // as in the checkpoint
};

class Importer {
 public:
  Importer(const std::string& path, CheckpointFormat format) : file_(TorchFile::read(path)), path_(path), format_(format) {}

  [[noreturn]] void fail(const std::string& what) const { throw InputError(path_, 0, what); }

  const PyValue& root_dict(const char* expected) const {
    const PyValue& r = file_.root();
    if (r.kind != PyValue::Kind::Dict)
      fail(std::string("not a ") + checkpoint_format_name(format_) + " checkpoint: the file holds a " + r.type_name() +
           ", expected a dict with " + expected);
    return r;
  }

  State state(const PyValue& root) {
    const PyValue* model = root.get("model");
    if (!model) fail(std::string("not a ") + checkpoint_format_name(format_) + " checkpoint: no 'model' entry (the state dict)");
    if (model->kind != PyValue::Kind::Dict) fail("field 'model' is a " + model->type_name() + ", expected a state dict");
    State s;
    for (const auto& [k, v] : model->dict) {
      if (k->kind != PyValue::Kind::Str) fail("field 'model' has a key that is a " + k->type_name() + ", not a name");
      std::string name = k->s;
      if (name.starts_with(kCompilePrefix)) name = name.substr(std::char_traits<char>::length(kCompilePrefix));
      if (v->kind != PyValue::Kind::Tensor) fail("model[" + foreign_text(k->s) + "] is a " + v->type_name() + ", not a tensor");
      if (!s.tensors.emplace(name, &v->tensor).second)
        fail("tensor " + shown_name(name) + " appears twice (with and without _orig_mod.)");
      s.order.push_back(name);
    }
    return s;
  }

  // The whole state dict against the network of `c`, before any Weights is built from it:
  // every name expected (none missing, none unexpected), every shape, dtype and storage,
  // each view inside its storage. And the tensors must fit the file: their bytes together
  // at most the file's plus its largest tensor's (a tied head shares the embedding's
  // storage), so no configuration claims more parameters than the file holds (a 497-byte
  // checkpoint once made `model import` allocate 1.6 GB before it said "missing tensor").
  void check_state(const State& s, const ModelConfig& c, const std::string& shape_note) const {
    const std::vector<Mapping> table = format_table(c, format_);
    std::set<std::string> known;
    for (const Mapping& m : table) known.insert(m.source);
    for (const std::string& name : s.order)
      if (!known.count(name)) {
        std::string why = "unexpected tensor " + shown_name(name) + " (not part of a " +
                          std::string(checkpoint_format_name(format_)) + " network " + shape_note + ")";
        if (name.ends_with(".bias") && name.find(format_ == CheckpointFormat::MapfGpt ? "transformer." : "shared_backbone.") == 0)
          why += ": the checkpoint has biases (bias=True); the backbone has none";
        fail(why);
      }
    uint64_t bytes = 0, largest = 0;
    for (const Mapping& m : table) {
      auto it = s.tensors.find(m.source);
      if (it == s.tensors.end()) {
        if (m.optional()) continue;
        fail("missing tensor " + m.source + " (expected shape " + model::shape_text(m.shape) + " for " + shape_note + ")");
      }
      const PyTensor& t = *it->second;
      if (t.shape != m.shape)
        fail("tensor " + m.source + " has shape " + model::shape_text(t.shape) + ", expected " + model::shape_text(m.shape) + " for " +
             shape_note);
      const uint64_t b = file_.check(t, m.source);  // at most the file's size each: the sum cannot wrap
      bytes += b;
      largest = std::max(largest, b);
    }
    if (bytes > file_.size() + largest)
      fail("the tensors of " + shape_note + " take " + std::to_string(bytes) + " bytes, more than the " +
           std::to_string(file_.size()) + "-byte file holds (views that share storages beyond a tied head)");
  }

  // Copies every mapped tensor into `w`, checking values (check_state checked the rest).
  void fill(const State& s, Weights& w) {
    const std::vector<Mapping> table = format_table(w.config(), format_);
    const Naming naming = naming_of(format_);
    for (const Mapping& m : table) {
      auto it = s.tensors.find(m.source);
      if (it == s.tensors.end()) continue;  // optional: check_state refused the others
      const PyTensor& t = *it->second;
      std::vector<float> v = file_.floats(t, m.source);
      if (m.target.empty()) {
        check_buffer(m, v, w.config());
        continue;
      }
      check_finite(m.source, v);
      if (m.rope_rows())
        v = reorder_rows(v, rope_row_order(w.config().d_model, w.config().world_heads), false);
      auto out = w.tensor(m.target);
      std::copy(v.begin(), v.end(), out.begin());
    }
    // The head is tied to the token embedding: a different lm_head would be silently dropped.
    const std::string head_name = model::tensor_name(TensorId::TiedHead, 0, naming);
    if (auto it = s.tensors.find(head_name); it != s.tensors.end()) {
      const std::vector<float> head = file_.floats(*it->second, head_name);
      const auto emb = w.tensor(TensorId::FastTokEmb);
      if (!std::equal(head.begin(), head.end(), emb.begin(), emb.end(),
                      [](float a, float b) { return std::bit_cast<uint32_t>(a) == std::bit_cast<uint32_t>(b); }))
        fail("tensor " + head_name + " differs from " + model::tensor_name(TensorId::FastTokEmb, 0, naming) +
             ": the fast head must be tied to the token embedding");
    }
  }

  void check_finite(const std::string& name, const std::vector<float>& v) const {
    for (size_t i = 0; i < v.size(); ++i)
      if (!std::isfinite(v[i]))
        fail("tensor " + name + " has a non-finite value (" + (std::isnan(v[i]) ? "nan" : "inf") + ") at element " +
             std::to_string(i));
  }

  void check_buffer(const Mapping& m, const std::vector<float>& v, const ModelConfig& c) const {
    if (m.row->id != TensorId::WorldRopeFreq) return;  // the mask and the value table carry nothing we need
    const int hd = c.world_head_dim();
    for (size_t i = 0; i < v.size(); ++i) {
      const double want = std::pow(static_cast<double>(c.rope_base), -2.0 * static_cast<double>(i) / hd);
      if (!(std::abs(v[i] - want) <= 1e-5 * want))
        fail("tensor " + m.source + " element " + std::to_string(i) + " is " + std::to_string(v[i]) +
             ", not RoPE base " + std::to_string(static_cast<int>(c.rope_base)) + "'s frequency " + std::to_string(want));
    }
  }

  const PyValue* field(const PyValue& d, const std::string& where, const std::string& key, PyValue::Kind kind,
                       bool required) const {
    const PyValue* v = d.get(key);
    if (!v) {
      if (required) fail(where + " has no '" + key + "'");
      return nullptr;
    }
    if (v->kind != kind) {
      PyValue probe(kind);
      fail(where + "['" + key + "'] is a " + v->type_name() + ", expected a " + probe.type_name());
    }
    return v;
  }

  const TorchFile& file() const { return file_; }
  const std::string& path() const { return path_; }

 private:
  TorchFile file_;
  std::string path_;
  CheckpointFormat format_;
};

std::string stem(const std::string& path) { return std::filesystem::path(path).stem().string(); }

std::string metadata(CheckpointFormat format, const std::string& path, const ImportOptions& o, const std::string& extra) {
  return std::string(R"({"imported_from": ")") + checkpoint_format_name(format) + R"(", "checkpoint": )" +
         json_string(std::filesystem::path(path).filename().string()) + R"(, "name": )" +
         json_string(o.name.empty() ? stem(path) : o.name) + extra + "}";
}

Imported import_mapf_gpt(const std::string& path, const ImportOptions& o) {
  Importer im(path, CheckpointFormat::MapfGpt);
  const PyValue& root = im.root_dict("'model' and 'model_args' (what MAPF-GPT's train.py saves)");
  const PyValue* args = root.get("model_args");
  if (!args) im.fail("not a mapf-gpt checkpoint: no 'model_args' entry (n_layer, n_head, n_embd, ...)");
  if (args->kind != PyValue::Kind::Dict) im.fail("field 'model_args' is a " + args->type_name() + ", expected a dict");
  auto integer = [&](const char* key) { return im.field(*args, "model_args", key, PyValue::Kind::Int, true)->i; };
  const int64_t layers = integer("n_layer"), heads = integer("n_head"), d = integer("n_embd");
  const int64_t block = integer("block_size");
  if (block != kBlock) im.fail("model_args['block_size'] is " + std::to_string(block) + "; only 256 (the observation length) is supported");
  const PyValue* vocab = args->get("vocab_size");
  if (!vocab || vocab->kind != PyValue::Kind::Int || vocab->i != kVocab)
    im.fail("model_args['vocab_size'] is " + (vocab ? (vocab->kind == PyValue::Kind::Int ? std::to_string(vocab->i) : vocab->type_name()) : std::string("missing")) +
            "; only MAPF-GPT's vocabulary of 67 tokens is supported");
  const PyValue* bias = im.field(*args, "model_args", "bias", PyValue::Kind::Bool, true);
  if (bias->b) im.fail("model_args['bias'] is True: networks with biases in the backbone are not supported (MAPF-GPT uses bias=False)");
  auto bad = [&](const std::string& what) { im.fail("model_args: " + what); };
  if (layers < 1 || layers > ModelConfig::kMaxLayers) bad("n_layer " + std::to_string(layers) + " is out of range");
  if (d < 1 || d > ModelConfig::kMaxWidth) bad("n_embd " + std::to_string(d) + " is out of range");
  if (heads < 1 || d % heads != 0) bad("n_head " + std::to_string(heads) + " does not divide n_embd " + std::to_string(d));

  ModelConfig c = ModelConfig::small().fast_only();
  c.d_model = static_cast<int>(d);
  c.backbone_layers = static_cast<int>(layers);
  c.backbone_heads = static_cast<int>(heads);
  c.validate();
  const State s = im.state(root);
  const std::string note = "n_layer=" + std::to_string(layers) + " n_head=" + std::to_string(heads) +
                           " n_embd=" + std::to_string(d);
  im.check_state(s, c, "(" + note + ")");
  Imported out{Weights(c), {}};
  im.fill(s, out.weights);
  if (const PyValue* dropout = args->get("dropout"); dropout && dropout->kind == PyValue::Kind::Float && dropout->f != 0)
    out.notes.push_back("model_args['dropout'] = " + std::to_string(dropout->f) + " is a training setting; inference runs without dropout");
  std::string extra = R"(, "model_args": {"n_layer": )" + std::to_string(layers) + R"(, "n_head": )" + std::to_string(heads) +
                      R"(, "n_embd": )" + std::to_string(d) + "}";
  if (const PyValue* it = root.get("iter_num"); it && it->kind == PyValue::Kind::Int) extra += R"(, "iter_num": )" + std::to_string(it->i);
  out.weights.metadata = metadata(CheckpointFormat::MapfGpt, path, o, extra);
  out.notes.push_back("fast-only model (" + note + "): runs as mapfw-fast and mapfw-fast+shield; it has no world head");
  return out;
}

// Distinct block indices under `prefix` ("shared_backbone." -> {0,1,2,3,4}).
int count_blocks(const State& s, const std::string& prefix) {
  std::set<int> seen;
  for (const auto& [name, t] : s.tensors) {
    if (!name.starts_with(prefix)) continue;
    const std::string rest = name.substr(prefix.size());
    const size_t dot = rest.find('.');
    if (dot == 0 || dot == std::string::npos || rest.find_first_not_of("0123456789") != dot) continue;
    if (dot > 4) continue;  // an index beyond 9999 is reported as unexpected by the table check
    seen.insert(std::stoi(rest.substr(0, dot)));
  }
  return seen.empty() ? 0 : *seen.rbegin() + 1;  // a gap shows up as a missing tensor
}

Imported import_mapf_world(const std::string& path, const ImportOptions& o) {
  Importer im(path, CheckpointFormat::MapfWorld);
  const PyValue& root = im.root_dict("'format_version', 'objective' and 'model' (what the release's train/main.py saves)");
  if (const PyValue* v = im.field(root, "checkpoint", "format_version", PyValue::Kind::Int, false)) {
    if (v->i == 2) im.fail("format_version 2 is the release's legacy world-head-only checkpoint: its fast head was never trained");
    if (v->i != 3) im.fail("format_version " + std::to_string(v->i) + " is not the release's format (3)");
  }
  if (const PyValue* v = im.field(root, "checkpoint", "objective", PyValue::Kind::Str, false); v && v->s != "joint_action_world")
    im.fail("objective '" + v->s + "' is not the release's joint_action_world");
  const State s = im.state(root);
  auto shape_of = [&](const std::string& name) -> const Shape& {
    auto it = s.tensors.find(name);
    if (it == s.tensors.end()) im.fail("missing tensor " + name);
    return it->second->shape;
  };
  const Shape& emb = shape_of("fast_token_embedding.weight");
  if (emb.size() != 2) im.fail("tensor fast_token_embedding.weight has shape " + model::shape_text(emb) + ", expected [67, n_embd]");
  if (emb[0] != kVocab) im.fail("tensor fast_token_embedding.weight: vocabulary " + std::to_string(emb[0]) + ", only 67 is supported");
  const Shape& pos = shape_of("fast_position_embedding.weight");
  if (pos.empty() || pos[0] != kBlock)
    im.fail("tensor fast_position_embedding.weight has shape " + model::shape_text(pos) + ": block_size must be 256");
  const int64_t d = emb[1];
  if (d < 1 || d > ModelConfig::kMaxWidth) im.fail("n_embd " + std::to_string(d) + " is out of range");
  const int layers = count_blocks(s, "shared_backbone."), world_layers = count_blocks(s, "world_branch.");
  if (layers < 1) im.fail("missing tensor shared_backbone.0.ln_1.weight (no backbone blocks)");
  if (world_layers < 1) im.fail("missing tensor world_branch.0.ln1.weight (no world blocks)");
  const Shape& freq = shape_of("world_branch.0.attn.inv_freq");
  if (freq.size() != 1 || freq[0] < 1 || d % (2 * freq[0]) != 0)
    im.fail("tensor world_branch.0.attn.inv_freq has shape " + model::shape_text(freq) + ", which gives no head dimension dividing n_embd");
  const int world_heads = static_cast<int>(d / (2 * freq[0]));

  // The backbone's heads are not in the state dict: our own exports record them,
  // the release defines them by its presets (5 heads of 32 at n_embd 160, 5 layers).
  std::string size;
  if (const PyValue* cfg = root.get("config"); cfg && cfg->kind == PyValue::Kind::Dict)
    if (const PyValue* ms = cfg->get("model_size"); ms && ms->kind == PyValue::Kind::Str) size = ms->s;
  if (!size.empty() && size != "small" && size != "base") im.fail("config['model_size'] '" + size + "' is not small or base");
  if (!size.empty() && (d != 160 || layers != 5 || world_layers != (size == "small" ? 4 : 8)))
    im.fail("config['model_size'] is " + size + " but the tensors give n_embd " + std::to_string(d) + ", " +
            std::to_string(layers) + " backbone and " + std::to_string(world_layers) + " world blocks");
  int heads = o.backbone_heads;
  tokens::SreConvention sre = tokens::SreConvention::Release;
  const PyValue* ours = root.get("mapfw");
  if (ours && ours->kind == PyValue::Kind::Dict) {
    if (const PyValue* h = ours->get("backbone_heads"); h && h->kind == PyValue::Kind::Int && heads == 0) heads = static_cast<int>(h->i);
    if (const PyValue* v = ours->get("sre"); v && v->kind == PyValue::Kind::Str && v->s == "paper") sre = tokens::SreConvention::Paper;
  }
  if (heads == 0 && d == 160 && layers == 5) heads = 5;
  if (heads == 0)
    im.fail("cannot tell the backbone's number of heads (n_embd " + std::to_string(d) + ", " + std::to_string(layers) +
            " blocks is not one of the release's presets): pass --backbone-heads N");
  if (d % heads != 0) im.fail("backbone heads " + std::to_string(heads) + " do not divide n_embd " + std::to_string(d));

  ModelConfig c = ModelConfig::small();
  c.d_model = static_cast<int>(d);
  c.backbone_layers = layers;
  c.backbone_heads = heads;
  c.world_layers = world_layers;
  c.world_heads = world_heads;
  c.sre = sre;
  try {
    c.validate();
  } catch (const std::invalid_argument& e) {
    im.fail(e.what());
  }
  const std::string note = "n_embd=" + std::to_string(d) + ", backbone " + std::to_string(layers) + "x" +
                           std::to_string(heads) + ", world " + std::to_string(world_layers) + "x" + std::to_string(world_heads);
  im.check_state(s, c, "(" + note + ")");
  Imported out{Weights(c), {}};
  im.fill(s, out.weights);
  std::string extra = R"(, "backbone_heads": )" + std::to_string(heads);
  if (const PyValue* st = root.get("step"); st && st->kind == PyValue::Kind::Int) extra += R"(, "step": )" + std::to_string(st->i);
  out.weights.metadata = metadata(CheckpointFormat::MapfWorld, path, o, extra);
  if (sre == tokens::SreConvention::Release)
    out.notes.push_back("the world path computes SRE as the release does (offsets 4..9 from the agent's position)");
  return out;
}

// ---- export ------------------------------------------------------------------------

class Exporter {
 public:
  explicit Exporter(const Weights& w) : w_(w) {}

  // A tensor of ours under the checkpoint's name.
  void tensor(const Mapping& m) {
    const auto data = w_.tensor(m.target);
    std::vector<float> v(data.begin(), data.end());
    if (m.rope_rows()) v = reorder_rows(v, rope_row_order(w_.config().d_model, w_.config().world_heads), true);
    add(m.source, w_.spec(m.target).shape, std::move(v));
  }
  // A second name for a storage already added (a tied tensor).
  void tied(const std::string& name, const std::string& to) {
    const auto& [key, shape] = keys_.at(to);
    pickle_entries_.push_back({name, key, shape});
  }
  void add(const std::string& name, const Shape& shape, std::vector<float> v) {
    const std::string key = std::to_string(storages_.size());
    storages_.push_back({key, std::move(v)});
    keys_[name] = {key, shape};
    pickle_entries_.push_back({name, key, shape});
  }
  // The state dict as an OrderedDict of tensors, in the order added.
  void state_dict(PickleWriter& p) const {
    p.begin_dict(true);
    for (const auto& e : pickle_entries_) {
      p.str(e.name);
      p.tensor("FloatStorage", e.key, e.shape);
    }
    p.end_dict();
  }
  void write(const std::string& path, const std::string& pickle) const {
    std::vector<std::pair<std::string, std::span<const float>>> s;
    for (const auto& [key, v] : storages_) s.push_back({key, v});
    write_torch_file(path, pickle, s);
  }

 private:
  struct Entry {
    std::string name, key;
    Shape shape;
  };
  const Weights& w_;
  std::vector<std::pair<std::string, std::vector<float>>> storages_;
  std::map<std::string, std::pair<std::string, Shape>> keys_;
  std::vector<Entry> pickle_entries_;
};

// The release's table of token values: -20..20 for ids 0..40, then -80, -40, 40; NaN: no number.
std::vector<float> release_token_values() {
  std::vector<float> values(kVocab, std::nanf(""));
  for (int t = 0; t <= 40; ++t) values[t] = static_cast<float>(t - 20);
  values[41] = -80.0f;
  values[42] = -40.0f;
  values[43] = 40.0f;
  return values;
}

// Every tensor of the format's table, in its order: ours under its name, the
// buffers made (the tied head shares the token embedding's storage); the causal
// mask is not written (nanoGPT and the release rebuild it).
void export_tensors(Exporter& e, const ModelConfig& c, CheckpointFormat format) {
  const int hd = c.world_head_dim();
  for (const Mapping& m : format_table(c, format)) {
    if (!m.optional()) {
      e.tensor(m);
      continue;
    }
    switch (m.row->id) {
      case TensorId::TiedHead: e.tied(m.source, model::tensor_name(TensorId::FastTokEmb, 0, naming_of(format))); break;
      case TensorId::SreTokenValues: e.add(m.source, m.shape, release_token_values()); break;
      case TensorId::WorldRopeFreq: {
        std::vector<float> freq(static_cast<size_t>(hd / 2));
        for (int i = 0; i < hd / 2; ++i)
          freq[i] = 1.0f / std::pow(c.rope_base, static_cast<float>(2 * i) / static_cast<float>(hd));
        e.add(m.source, m.shape, std::move(freq));
        break;
      }
      default: break;  // the causal mask
    }
  }
}

}  // namespace

CheckpointFormat parse_checkpoint_format(const std::string& name) {
  if (name == "mapf-gpt") return CheckpointFormat::MapfGpt;
  if (name == "mapf-world") return CheckpointFormat::MapfWorld;
  throw std::invalid_argument("unknown checkpoint format '" + name + "' (expected mapf-gpt or mapf-world)");
}

const char* checkpoint_format_name(CheckpointFormat f) { return f == CheckpointFormat::MapfGpt ? "mapf-gpt" : "mapf-world"; }

Imported import_checkpoint(const std::string& path, CheckpointFormat format, const ImportOptions& options) {
  return format == CheckpointFormat::MapfGpt ? import_mapf_gpt(path, options) : import_mapf_world(path, options);
}

std::vector<std::string> export_checkpoint(const Weights& w, CheckpointFormat format, const std::string& path) {
  const ModelConfig& c = w.config();
  std::vector<std::string> notes;
  if (c.vocab != kVocab || c.seq_len != kBlock || c.mlp_ratio != 4)
    throw InputError(path, 0, "only models with vocabulary 67, 256 positions and MLP ratio 4 can be exported (this is " + c.describe() + ")");
  Exporter e(w);
  PickleWriter p;
  p.begin_dict(false);
  if (format == CheckpointFormat::MapfGpt) {
    export_tensors(e, c, format);
    p.str("model");
    e.state_dict(p);
    p.str("model_args");
    p.begin_dict(false);
    for (auto [k, v] : {std::pair{"n_layer", c.backbone_layers}, {"n_head", c.backbone_heads}, {"n_embd", c.d_model},
                        {"block_size", kBlock}, {"vocab_size", kVocab}}) {
      p.str(k);
      p.integer(v);
    }
    p.str("bias");
    p.boolean(false);
    // An int: torch 1.13's weights-only loader has no BINFLOAT (GPTConfig takes 0 as 0.0).
    p.str("dropout");
    p.integer(0);
    p.end_dict();
    p.str("iter_num");
    p.integer(0);
    p.str("config");
    p.begin_dict(false);
    p.str("mapfw_metadata");
    p.str(w.metadata);
    p.end_dict();
    if (c.world) notes.push_back("the world branch is not part of a MAPF-GPT network and was left out");
  } else {
    if (!c.world)
      throw InputError(path, 0, "the model has no world head (a fast-only model): the release's network needs one; export it --to mapf-gpt");
    export_tensors(e, c, format);
    p.str("format_version");
    p.integer(3);
    p.str("model_layout");
    p.str("shared_backbone_v1");
    p.str("objective");
    p.str("joint_action_world");
    p.str("supervised_heads");
    p.begin_list();
    p.str("action");
    p.str("world");
    p.end_list();
    p.str("model");
    e.state_dict(p);
    const bool preset = c.d_model == 160 && c.backbone_layers == 5 && c.backbone_heads == 5 &&
                        ((c.world_layers == 4 && c.world_heads == 4) || (c.world_layers == 8 && c.world_heads == 8));
    p.str("config");
    p.begin_dict(false);
    if (preset) {
      p.str("model_size");
      p.str(c.world_layers == 4 ? "small" : "base");
    }
    p.end_dict();
    if (!preset)
      notes.push_back("the shape " + c.describe() + " is not one of the release's presets (small, base): its loader will not build it");
    // What the release's format cannot say, for our import (the release's loaders ignore it).
    p.str("mapfw");
    p.begin_dict(false);
    p.str("backbone_heads");
    p.integer(c.backbone_heads);
    p.str("sre");
    p.str(c.sre == tokens::SreConvention::Paper ? "paper" : "release");
    p.str("metadata");
    p.str(w.metadata);
    p.end_dict();
    if (c.sre == tokens::SreConvention::Paper)
      notes.push_back("this model's SRE uses the displacement at agent offsets 4..9 (ours); the release's code computes the "
                      "position there, so its world head sees other inputs in the release (the fast head is unaffected)");
  }
  p.end_dict();
  e.write(path, p.finish());
  return notes;
}

}  // namespace mapfw::interop
