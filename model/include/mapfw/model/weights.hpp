#pragma once
// The MAPF-World weight file (format in docs/weights.md): magic, version,
// config, metadata, tensor table, 64-byte aligned little-endian float32 data
// and an FNV-1a 64 checksum over everything before it. C++ standard library
// only, so the trainer (train/) can write files through this header.
// The checksum guards the file against damage; it is not the model's name. A
// model is named, in results and logs, by content_sha256: the SHA-256 of its
// canonical content (configuration and tensors), which survives an export and
// import; the SHA-256 of the file is its provenance (docs/weights.md).
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "mapfw/model/config.hpp"
#include "mapfw/model/tensor_table.hpp"

namespace mapfw::model {

inline constexpr char kWeightMagic[8] = {'M', 'A', 'P', 'F', 'W', 'W', 'T', '\n'};
// The newest version this build reads and writes; version 1 files (every model
// with a world branch and our SRE) are read, and still written as version 1.
inline constexpr uint32_t kWeightVersion = 2;

struct TensorSpec {
  std::string name;
  std::vector<int64_t> shape;
  int64_t numel() const;
};

// Every tensor of a configuration, with its shape, in the canonical order
// (the order of the file's tensor table; the contract in docs/weights.md),
// made from the one tensor table (tensor_table.hpp).
std::vector<TensorSpec> tensor_specs(const ModelConfig& config);

class Weights {
 public:
  // All tensors of `config`, zero-filled (the trainer fills them, then writes).
  explicit Weights(const ModelConfig& config);

  const ModelConfig& config() const { return config_; }
  const std::vector<TensorSpec>& specs() const { return specs_; }
  bool has(std::string_view name) const;
  // Row-major data of one tensor; throws std::out_of_range naming an unknown tensor.
  std::span<float> tensor(std::string_view name);
  std::span<const float> tensor(std::string_view name) const;
  const TensorSpec& spec(std::string_view name) const;
  // The same by the tensor table's id (tensor_table.hpp); block: which backbone
  // or world block (ignored for the other tensors).
  std::span<const float> tensor(TensorId id, int block = 0) const;
  const TensorSpec& spec(TensorId id, int block = 0) const;
  int64_t parameter_count() const;

  // Free text stored with the weights (e.g. the trainer's JSON: steps, loss, data).
  std::string metadata;

  // The file's FNV-1a 64 checksum (16 hex digits) of the file these weights were
  // read from or last written to; empty for weights never read or written. An
  // integrity check, not the model's identity (that is content_sha256).
  const std::string& checksum() const { return checksum_; }

  // Every byte of the file these weights were read from (read_weights keeps the
  // whole file; its SHA-256 is the file's provenance); empty for weights that were
  // not read from a file or were written since. (Writing through tensor() changes
  // these bytes too.)
  std::string_view file_bytes() const;

 private:
  friend Weights read_weights(const std::string& path);
// The same checks over a weight file's bytes held in memory (e.g. an uploaded
// model); errors name `source`.
Weights weights_from_bytes(std::string_view file, const std::string& source);
  friend Weights weights_from_bytes(std::string_view file, const std::string& source);
  friend void parse_weights(Weights& w, size_t file_bytes, const std::string& source);
  friend std::string write_weights(const std::string& path, Weights& weights);
  Weights() = default;
  size_t index_of(std::string_view name) const;

  ModelConfig config_;
  std::vector<TensorSpec> specs_;
  std::vector<size_t> offsets_;  // float index of each tensor in storage_
  // The tensors; after read_weights it is the whole file (read in one call).
  std::vector<float> storage_;
  size_t file_size_ = 0;  // bytes of the file in storage_ (read_weights only)
  std::string checksum_;
};

// Reads and checks a weight file: magic, version, config, the tensor table
// against tensor_specs(config) (names and shapes), sizes, and the checksum.
// Throws mapfw::InputError naming the file and the field on any mismatch.
Weights read_weights(const std::string& path);
// The same checks over a weight file's bytes held in memory (e.g. an uploaded
// model); errors name `source`.
Weights weights_from_bytes(std::string_view file, const std::string& source);

// Writes atomically (temporary file + rename); returns and records the checksum.
std::string write_weights(const std::string& path, Weights& weights);

// GPT-2 style initialisation, deterministic by seed: Linear and embedding
// weights N(0, 0.02) (residual projections 0.02/sqrt(2*layers)), SRE and
// biases small uniform, norm weights 1. For tests and as a trainer start.
Weights random_weights(const ModelConfig& config, uint64_t seed);

// The model's name (docs/weights.md, "Model identity"): the SHA-256, 64 lowercase
// hex digits, of its canonical content: a domain tag, every configuration field
// (flags included) and every tensor's name, shape and float32 bytes in the
// canonical order, little-endian. Not part of it: the metadata, the file version,
// offsets, padding and checksum, so the same network has the same name in a file
// `model init` wrote and in one `model import` made of its export.
std::string content_sha256(const Weights& weights);

// FNV-1a 64 over bytes (the weight file's checksum).
uint64_t fnv1a64(const void* data, size_t bytes, uint64_t h = 0xcbf29ce484222325ull);

}  // namespace mapfw::model
