#include "mapfw/model/tensor_table.hpp"

#include <stdexcept>

namespace mapfw::model {

std::string shape_text(std::span<const int64_t> shape) {
  std::string s = "[";
  for (size_t i = 0; i < shape.size(); ++i) s += (i ? "," : "") + std::to_string(shape[i]);
  return s + "]";
}

namespace {

constexpr bool indexed_by_id() {
  for (size_t i = 0; i < std::size(kTensorTable); ++i)
    if (static_cast<size_t>(kTensorTable[i].id) != i) return false;
  return true;
}
static_assert(indexed_by_id(), "kTensorTable lists every TensorId once, in the enum's order");

constexpr bool stored_rows_have_an_init() {
  for (const TensorRow& row : kTensorTable)
    if ((row.names[static_cast<size_t>(Naming::Mapfw)] != nullptr) != (row.init.kind != InitKind::None)) return false;
  return true;
}
static_assert(stored_rows_have_an_init(), "every tensor of the weight file has an init rule, and no buffer has one");

// The weight file lists the fast norm right after the fast embeddings (the order
// version 1 fixed); a checkpoint follows PyTorch's module order (kTensorTable's).
constexpr TensorPart kFileParts[] = {TensorPart::FastInput, TensorPart::FastOutput, TensorPart::Backbone,
                                     TensorPart::WorldInput, TensorPart::World, TensorPart::WorldOutput};
constexpr TensorPart kCheckpointParts[] = {TensorPart::FastInput, TensorPart::Backbone, TensorPart::FastOutput,
                                           TensorPart::WorldInput, TensorPart::World, TensorPart::WorldOutput};

bool is_world(TensorPart p) { return p == TensorPart::WorldInput || p == TensorPart::World || p == TensorPart::WorldOutput; }

int blocks_of(TensorPart p, const ModelConfig& c) {
  return p == TensorPart::Backbone ? c.backbone_layers : p == TensorPart::World ? c.world_layers : 1;
}

}  // namespace

int64_t dim_size(Dim d, const ModelConfig& c) {
  switch (d) {
    case Dim::None: break;
    case Dim::One: return 1;
    case Dim::V: return c.vocab;
    case Dim::L: return c.seq_len;
    case Dim::D: return c.d_model;
    case Dim::D3: return 3 * int64_t{c.d_model};
    case Dim::F: return c.mlp_width();
    case Dim::Sre: return kSreFeatures;
    case Dim::HalfHead: return c.world_head_dim() / 2;
  }
  return 0;
}

const TensorRow& tensor_row(TensorId id) { return kTensorTable[static_cast<size_t>(id)]; }

std::string block_prefix(TensorPart part, Naming naming, int block) {
  static constexpr const char* kBackbone[] = {"backbone.", "transformer.h.", "shared_backbone."};
  static constexpr const char* kWorld[] = {"world.", nullptr, "world_branch."};
  const char* p = part == TensorPart::Backbone ? kBackbone[static_cast<int>(naming)]
                  : part == TensorPart::World  ? kWorld[static_cast<int>(naming)]
                                               : nullptr;
  return p ? p + std::to_string(block) + "." : std::string();
}

std::string tensor_name(TensorId id, int block, Naming naming) {
  const TensorRow& row = tensor_row(id);
  const char* name = row.names[static_cast<size_t>(naming)];
  if (!name)
    throw std::invalid_argument("tensor id " + std::to_string(static_cast<int>(id)) + " has no name in naming " +
                                std::to_string(static_cast<int>(naming)));
  return block_prefix(row.part, naming, block) + name;
}

std::vector<int64_t> tensor_shape(const TensorRow& row, const ModelConfig& c) {
  std::vector<int64_t> shape;
  for (Dim d : row.shape)
    if (d != Dim::None) shape.push_back(dim_size(d, c));
  return shape;
}

int64_t tensor_numel(const TensorRow& row, const ModelConfig& c) {
  int64_t n = 1;
  for (Dim d : row.shape)
    if (d != Dim::None) n *= dim_size(d, c);
  return n;
}

std::vector<TensorEntry> tensor_entries(const ModelConfig& c, Naming naming) {
  std::vector<TensorEntry> out;
  const bool file = naming == Naming::Mapfw;
  for (TensorPart part : file ? std::span<const TensorPart>(kFileParts) : std::span<const TensorPart>(kCheckpointParts)) {
    if (is_world(part) && !c.world) continue;
    for (int block = 0; block < blocks_of(part, c); ++block)
      for (const TensorRow& row : kTensorTable)
        if (row.part == part && row.names[static_cast<size_t>(naming)])
          out.push_back({&row, block, tensor_name(row.id, block, naming), tensor_shape(row, c)});
  }
  return out;
}

int64_t stored_parameter_count(const ModelConfig& c, bool with_world) {
  int64_t n = 0;
  for (const TensorRow& row : kTensorTable)
    if (row.names[static_cast<size_t>(Naming::Mapfw)] && (with_world || !is_world(row.part)))
      n += blocks_of(row.part, c) * tensor_numel(row, c);
  return n;
}

}  // namespace mapfw::model
