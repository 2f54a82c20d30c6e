#include "mapfw/model/weights.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <stdexcept>

#include "mapfw/core/atomic_file.hpp"
#include "mapfw/core/byte_io.hpp"
#include "mapfw/core/errors.hpp"
#include "mapfw/core/rng.hpp"
#include "mapfw/core/sha256.hpp"
#include "mapfw/model/tensor_table.hpp"

static_assert(std::endian::native == std::endian::little,
              "the weight file is little-endian and is read without byte swapping");

namespace mapfw::model {

namespace {

constexpr size_t kAlign = 64;   // data region and every tensor start on a 64-byte boundary
constexpr uint32_t kDtypeF32 = 1;
// Version 2's flags word (after rope_base). Zero means what version 1 means, and
// such files are still written as version 1 (readable by older builds).
constexpr uint32_t kFlagFastOnly = 1u << 0;    // no world branch
constexpr uint32_t kFlagReleaseSre = 1u << 1;  // SRE offsets 4..9 = position (tokens::SreConvention::Release)
constexpr uint32_t kKnownFlags = kFlagFastOnly | kFlagReleaseSre;

uint32_t flags_of(const ModelConfig& c) {
  return (c.world ? 0u : kFlagFastOnly) | (c.sre == tokens::SreConvention::Release ? kFlagReleaseSre : 0u);
}

size_t align_up(size_t n) { return (n + kAlign - 1) / kAlign * kAlign; }

// Appends little-endian scalars and strings to a byte buffer (core's writer).
struct HeaderWriter {
  std::vector<char> bytes;
  ByteWriter<std::vector<char>> w{bytes};
  HeaderWriter() { bytes.reserve(4096); }  // a header's size: one allocation (and no GCC 12 false stringop-overflow)
  HeaderWriter(const HeaderWriter&) = delete;  // w refers to this object's bytes
  template <class T>
  void put(T v) {
    w.put<T>(v);
  }
  void put_string(const std::string& s) {
    put<uint32_t>(static_cast<uint32_t>(s.size()));
    w.bytes(s);
  }
};

// Reads the header fields back (core's bounds-checked cursor), naming the field in every error.
struct HeaderReader {
  ByteReader r;
  const std::string& path;
  template <class T>
  T get(const char* field) {
    if (!r.fits(r.pos(), sizeof(T))) throw InputError(path, 0, "truncated header while reading " + std::string(field));
    return r.get<T>();
  }
  std::string get_string(const char* field, size_t max_len) {
    const uint32_t n = get<uint32_t>(field);
    if (n > max_len || !r.fits(r.pos(), n)) throw InputError(path, 0, "bad length " + std::to_string(n) + " of " + field);
    return std::string(r.bytes(n));
  }
};

// The sizes and constants, in the order of the file's header and of the content hash.
void put_config_fields(HeaderWriter& w, const ModelConfig& c) {
  for (int v : {c.vocab, c.seq_len, c.d_model, c.backbone_layers, c.backbone_heads, c.world_layers, c.world_heads,
                c.mlp_ratio})
    w.put<uint32_t>(static_cast<uint32_t>(v));
  w.put<float>(c.ln_eps);
  w.put<float>(c.rms_eps);
  w.put<float>(c.rope_base);
}

void put_config(HeaderWriter& w, const ModelConfig& c) {
  put_config_fields(w, c);
  if (const uint32_t flags = flags_of(c)) w.put<uint32_t>(flags);  // version 2 only
}

ModelConfig get_config(HeaderReader& r) {
  ModelConfig c;
  for (auto [field, name] : {std::pair{&c.vocab, "config.vocab"}, {&c.seq_len, "config.seq_len"},
                             {&c.d_model, "config.d_model"}, {&c.backbone_layers, "config.backbone_layers"},
                             {&c.backbone_heads, "config.backbone_heads"}, {&c.world_layers, "config.world_layers"},
                             {&c.world_heads, "config.world_heads"}, {&c.mlp_ratio, "config.mlp_ratio"}}) {
    const uint32_t v = r.get<uint32_t>(name);
    if (v > 1u << 20) throw InputError(r.path, 0, std::string(name) + " = " + std::to_string(v) + " is implausible");
    *field = static_cast<int>(v);
  }
  c.ln_eps = r.get<float>("config.ln_eps");
  c.rms_eps = r.get<float>("config.rms_eps");
  c.rope_base = r.get<float>("config.rope_base");
  return c;
}

void get_flags(HeaderReader& r, ModelConfig& c) {
  const uint32_t flags = r.get<uint32_t>("config.flags");
  if (flags & ~kKnownFlags)
    throw InputError(r.path, 0, "config.flags " + std::to_string(flags) + " has bits this build does not know");
  c.world = !(flags & kFlagFastOnly);
  c.sre = flags & kFlagReleaseSre ? tokens::SreConvention::Release : tokens::SreConvention::Paper;
}

std::string hex64(uint64_t h) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

}  // namespace

int64_t TensorSpec::numel() const {
  int64_t n = 1;
  for (int64_t d : shape) n *= d;
  return n;
}

std::vector<TensorSpec> tensor_specs(const ModelConfig& c) {
  std::vector<TensorSpec> s;
  for (TensorEntry& e : tensor_entries(c, Naming::Mapfw)) s.push_back({std::move(e.name), std::move(e.shape)});
  return s;
}

Weights::Weights(const ModelConfig& config) : config_(config), specs_(tensor_specs(config)) {
  config_.validate();
  size_t floats = 0;
  for (const TensorSpec& t : specs_) {
    offsets_.push_back(floats);
    floats += align_up(static_cast<size_t>(t.numel()) * sizeof(float)) / sizeof(float);
  }
  storage_.assign(floats, 0.0f);
}

size_t Weights::index_of(std::string_view name) const {
  for (size_t i = 0; i < specs_.size(); ++i)
    if (specs_[i].name == name) return i;
  throw std::out_of_range("no tensor named '" + std::string(name) + "' in the model (" + config_.describe() + ")");
}

bool Weights::has(std::string_view name) const {
  return std::any_of(specs_.begin(), specs_.end(), [&](const TensorSpec& t) { return t.name == name; });
}

std::span<float> Weights::tensor(std::string_view name) {
  const size_t i = index_of(name);
  return {storage_.data() + offsets_[i], static_cast<size_t>(specs_[i].numel())};
}

std::span<const float> Weights::tensor(std::string_view name) const {
  const size_t i = index_of(name);
  return {storage_.data() + offsets_[i], static_cast<size_t>(specs_[i].numel())};
}

const TensorSpec& Weights::spec(std::string_view name) const { return specs_[index_of(name)]; }

std::span<const float> Weights::tensor(TensorId id, int block) const { return tensor(tensor_name(id, block)); }
const TensorSpec& Weights::spec(TensorId id, int block) const { return spec(tensor_name(id, block)); }

std::string_view Weights::file_bytes() const { return {reinterpret_cast<const char*>(storage_.data()), file_size_}; }

int64_t Weights::parameter_count() const {
  int64_t n = 0;
  for (const TensorSpec& t : specs_) n += t.numel();
  return n;
}

uint64_t fnv1a64(const void* data, size_t bytes, uint64_t h) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (size_t i = 0; i < bytes; ++i) {
    h ^= p[i];
    h *= 0x100000001b3ull;
  }
  return h;
}

std::string write_weights(const std::string& path, Weights& weights) {
  // Header: everything up to the data region, padded to the alignment.
  HeaderWriter w;
  w.w.bytes(kWeightMagic, sizeof kWeightMagic);
  w.put<uint32_t>(flags_of(weights.config_) ? kWeightVersion : 1u);
  w.put<uint32_t>(kDtypeF32);
  const size_t sizes_at = w.bytes.size();
  w.put<uint64_t>(0);  // header bytes, patched below
  w.put<uint64_t>(0);  // data bytes, patched below
  put_config(w, weights.config_);
  w.put_string(weights.metadata);
  w.put<uint32_t>(static_cast<uint32_t>(weights.specs_.size()));
  uint64_t data_bytes = 0;
  std::vector<uint64_t> file_offsets;
  for (const TensorSpec& t : weights.specs_) {
    w.put_string(t.name);
    w.put<uint32_t>(static_cast<uint32_t>(t.shape.size()));
    for (int64_t d : t.shape) w.put<uint64_t>(static_cast<uint64_t>(d));
    w.put<uint64_t>(data_bytes);
    file_offsets.push_back(data_bytes);
    data_bytes += align_up(static_cast<size_t>(t.numel()) * sizeof(float));
  }
  const uint64_t header_bytes = align_up(w.bytes.size());
  w.bytes.resize(header_bytes, 0);
  w.w.patch<uint64_t>(sizes_at, header_bytes);
  w.w.patch<uint64_t>(sizes_at + 8, data_bytes);

  // Data: each tensor at its aligned offset, zero padding between.
  std::vector<char> data(data_bytes, 0);
  for (size_t i = 0; i < weights.specs_.size(); ++i) {
    const auto t = weights.tensor(weights.specs_[i].name);
    std::memcpy(data.data() + file_offsets[i], t.data(), t.size_bytes());
  }
  const uint64_t hash = fnv1a64(data.data(), data.size(), fnv1a64(w.bytes.data(), w.bytes.size()));

  // mapfw::AtomicFile: temporary file, fsync, rename, fsync of the directory; WriteError
  // naming the path on failure, and nothing left behind.
  AtomicFile out(path);
  out.write(w.bytes.data(), w.bytes.size());
  out.write(data.data(), data.size());
  char hash_bytes[8];
  store_le(hash_bytes, hash);
  out.write(hash_bytes, sizeof hash_bytes);
  out.commit();
  weights.checksum_ = hex64(hash);
  weights.file_size_ = 0;  // storage_ no longer mirrors a file (it may never have)
  return weights.checksum_;
}

Weights read_weights(const std::string& path) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) throw InputError(path, 0, "cannot open weight file");
  const auto file_bytes = static_cast<size_t>(in.tellg());
  in.seekg(0);
  // The whole file in one read, into float storage so the tensors need no copy.
  Weights wts;
  wts.storage_.resize((file_bytes + sizeof(float) - 1) / sizeof(float));
  in.read(reinterpret_cast<char*>(wts.storage_.data()), static_cast<std::streamsize>(file_bytes));
  if (!in) throw InputError(path, 0, "cannot read " + std::to_string(file_bytes) + " bytes");
  parse_weights(wts, file_bytes, path);
  return wts;
}

Weights weights_from_bytes(std::string_view file, const std::string& source) {
  Weights wts;
  wts.storage_.resize((file.size() + sizeof(float) - 1) / sizeof(float));
  std::memcpy(wts.storage_.data(), file.data(), file.size());
  parse_weights(wts, file.size(), source);
  return wts;
}

void parse_weights(Weights& wts, size_t file_bytes, const std::string& path) {
  const char* bytes = reinterpret_cast<const char*>(wts.storage_.data());

  if (file_bytes < sizeof kWeightMagic || std::memcmp(bytes, kWeightMagic, sizeof kWeightMagic) != 0)
    throw InputError(path, 0, "not a mapfw weight file (bad magic)");
  HeaderReader r{ByteReader(bytes, file_bytes), path};
  r.r.seek(sizeof kWeightMagic);
  const uint32_t version = r.get<uint32_t>("version");
  if (version != 1 && version != kWeightVersion)
    throw InputError(path, 0, "weight file version " + std::to_string(version) + " is not supported (this build reads versions 1 and " +
                                  std::to_string(kWeightVersion) + ")");
  const uint32_t dtype = r.get<uint32_t>("dtype");
  if (dtype != kDtypeF32) throw InputError(path, 0, "dtype " + std::to_string(dtype) + " is not supported (1 = float32)");
  const uint64_t header_bytes = r.get<uint64_t>("header_bytes");
  const uint64_t data_bytes = r.get<uint64_t>("data_bytes");
  // Compared without sums that could wrap (two huge sizes must not add up to the file's length).
  if (header_bytes % kAlign != 0 || data_bytes % kAlign != 0 || file_bytes < sizeof(uint64_t) ||
      header_bytes > file_bytes - sizeof(uint64_t) || data_bytes != file_bytes - sizeof(uint64_t) - header_bytes)
    throw InputError(path, 0, "file is " + std::to_string(file_bytes) + " bytes but the header declares " +
                                  std::to_string(header_bytes) + " header + " + std::to_string(data_bytes) +
                                  " data + 8 hash bytes (truncated or corrupt)");
  r.r.narrow(header_bytes);

  // The checksum first: a flipped byte anywhere is reported as corruption.
  const uint64_t stored_hash = load_le<uint64_t>(bytes + header_bytes + data_bytes);
  const uint64_t hash = fnv1a64(bytes, header_bytes + data_bytes);
  if (hash != stored_hash)
    throw InputError(path, 0, "checksum mismatch (stored " + hex64(stored_hash) + ", computed " + hex64(hash) +
                                  "): the file is corrupt");

  wts.config_ = get_config(r);
  if (version >= 2) get_flags(r, wts.config_);
  try {
    wts.config_.validate();
  } catch (const std::invalid_argument& e) {
    throw InputError(path, 0, e.what());
  }
  // The parameters the config needs must fit in the data region before the
  // table is built or anything is allocated for them (validate() bounds every
  // size, so the count below is exact in 64 bits).
  const uint64_t parameter_bytes = static_cast<uint64_t>(wts.config_.parameter_count()) * sizeof(float);
  if (parameter_bytes > data_bytes)
    throw InputError(path, 0, "config " + wts.config_.describe() + " needs " + std::to_string(parameter_bytes) +
                                  " bytes of parameters, more than the file's data region of " +
                                  std::to_string(data_bytes) + " bytes");
  wts.metadata = r.get_string("metadata", header_bytes);
  wts.specs_ = tensor_specs(wts.config_);
  const uint32_t count = r.get<uint32_t>("tensor_count");
  if (count != wts.specs_.size())
    throw InputError(path, 0, "tensor_count " + std::to_string(count) + " but config " + wts.config_.describe() +
                                  " has " + std::to_string(wts.specs_.size()) + " tensors");
  const size_t data_begin = header_bytes / sizeof(float);
  for (const TensorSpec& expected : wts.specs_) {
    const std::string name = r.get_string("tensor name", 256);
    if (name != expected.name)
      throw InputError(path, 0, "tensor table: found '" + name + "' where '" + expected.name + "' was expected");
    const uint32_t ndim = r.get<uint32_t>("tensor ndim");
    if (ndim > 8) throw InputError(path, 0, "tensor " + name + ": ndim " + std::to_string(ndim));
    std::vector<int64_t> shape(ndim);
    for (auto& d : shape) d = static_cast<int64_t>(r.get<uint64_t>("tensor dim"));
    if (shape != expected.shape)
      throw InputError(path, 0, "tensor " + name + " has shape " + shape_text(shape) + ", expected " +
                                    shape_text(expected.shape));
    const uint64_t offset = r.get<uint64_t>("tensor offset");
    const uint64_t bytes = static_cast<uint64_t>(expected.numel()) * sizeof(float);
    if (offset % kAlign != 0 || offset > data_bytes || bytes > data_bytes - offset)  // no offset + bytes: it could wrap
      throw InputError(path, 0, "tensor " + name + ": offset " + std::to_string(offset) + " outside the data region");
    wts.offsets_.push_back(data_begin + offset / sizeof(float));
  }
  wts.file_size_ = file_bytes;
  wts.checksum_ = hex64(hash);
}

std::string content_sha256(const Weights& w) {
  // The canonical content, independent of the file's layout: a domain tag, the
  // configuration (every field, flags included, little-endian), then each tensor
  // in the canonical order as name, shape and float32 bytes. Not hashed: the
  // version (it follows from the flags), metadata, offsets, padding, the checksum.
  Sha256 h;
  HeaderWriter head;
  head.w.bytes("mapfw model content 1\n");
  put_config_fields(head, w.config());
  head.put<uint32_t>(flags_of(w.config()));
  head.put<uint32_t>(static_cast<uint32_t>(w.specs().size()));
  h.update({head.bytes.data(), head.bytes.size()});
  for (const TensorSpec& t : w.specs()) {
    HeaderWriter entry;
    entry.put_string(t.name);
    entry.put<uint32_t>(static_cast<uint32_t>(t.shape.size()));
    for (int64_t d : t.shape) entry.put<uint64_t>(static_cast<uint64_t>(d));
    h.update({entry.bytes.data(), entry.bytes.size()});
    const auto data = w.tensor(t.name);
    h.update({reinterpret_cast<const char*>(data.data()), data.size_bytes()});
  }
  return h.hex();
}

Weights random_weights(const ModelConfig& config, uint64_t seed) {
  Weights w(config);
  Rng rng(seed);
  auto normal = [&](float sd) {  // Box-Muller on the project's portable generator
    const double u1 = 1.0 - rng.uniform(), u2 = rng.uniform();
    return static_cast<float>(sd * std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2));
  };
  auto uniform = [&](float bound) { return static_cast<float>((2.0 * rng.uniform() - 1.0) * bound); };
  const float residual_sd = 0.02f / std::sqrt(2.0f * static_cast<float>(config.backbone_layers));
  for (const TensorEntry& e : tensor_entries(config, Naming::Mapfw)) {
    auto data = w.tensor(e.name);
    const Init init = e.row->init;
    switch (init.kind) {
      case InitKind::Ones: std::fill(data.begin(), data.end(), 1.0f); break;
      case InitKind::Normal: for (float& x : data) x = normal(0.02f); break;
      case InitKind::Residual: for (float& x : data) x = normal(residual_sd); break;
      case InitKind::Linear: {
        const float bound = 1.0f / std::sqrt(static_cast<float>(dim_size(init.fan_in, config)));
        for (float& x : data) x = uniform(bound);
        break;
      }
      case InitKind::None: throw std::logic_error("tensor " + e.name + " has no init rule");
    }
  }
  return w;
}

}  // namespace mapfw::model
