#pragma once
// Every tensor of the network in one table (docs/weights.md, "Tensors"): its id,
// its part of the network, its name in our weight file and in the two PyTorch
// formats we import and export (MAPF-GPT's train.py and the MAPF-World release),
// its shape, and how random_weights initialises it. The weight file's tensor list
// and order (tensor_specs, read_weights, write_weights), random_weights, the
// parameter counts, the engine's binding and interop's import and export tables
// are all made from it, so adding a tensor is one row here (and its use in the
// engine). C++ standard library only, like the rest of the weight-file code.
#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "mapfw/model/config.hpp"

namespace mapfw::model {

// Every tensor a weight file or a checkpoint of either format holds. The Block*
// and World* ids exist once per backbone or world block.
enum class TensorId : uint8_t {
  FastTokEmb, FastPosEmb,
  BlockLn1, BlockQkv, BlockProj, BlockLn2, BlockFc, BlockFcProj, BlockCausalMask,
  FastNorm, TiedHead,
  WorldTokEmb, SreWeight, SreBias, SreTokenValues,
  WorldNorm1, WorldQkv, WorldQkvBias, WorldProj, WorldProjBias, WorldRopeFreq, WorldNorm2,
  WorldFc, WorldFcBias, WorldFcProj, WorldFcProjBias,
  WorldNormF, WorldHead, WorldHeadBias,
};

// The parts of the network, in PyTorch's module order (a checkpoint's order).
// Backbone and World tensors repeat per block, named under the block's prefix.
enum class TensorPart : uint8_t { FastInput, Backbone, FastOutput, WorldInput, World, WorldOutput };

// The three spellings of a tensor's name (index into TensorRow::names).
enum class Naming : uint8_t { Mapfw, MapfGpt, Release };

// Sizes of the shape column: V = vocab, L = seq_len, D = d_model, D3 = 3 x D,
// F = mlp width, Sre = the SRE's 3 features, HalfHead = world head dim / 2.
enum class Dim : uint8_t { None, One, V, L, D, D3, F, Sre, HalfHead };

// random_weights' rule: norm weights 1; N(0, 0.02); N(0, 0.02 / sqrt(2 x backbone
// layers)) for the backbone's residual projections; PyTorch's default Linear
// init, uniform(+-1/sqrt(fan_in)), with the fan-in of the Linear's weight.
enum class InitKind : uint8_t { None, Ones, Normal, Residual, Linear };
struct Init {
  InitKind kind = InitKind::None;
  Dim fan_in = Dim::None;  // Linear only
};

struct TensorRow {
  TensorId id;
  TensorPart part;
  // By Naming; a block's tensors under the block's prefix (block_prefix). nullptr:
  // not in that format; a null Mapfw name is a checkpoint buffer the weight file
  // does not hold (the import checks or ignores it, the export makes it).
  std::array<const char*, 3> names;
  std::array<Dim, 4> shape;
  Init init;
  // The release pairs RoPE dimensions (2i, 2i+1) where we pair (i, i + hd/2): its
  // q and k rows are permuted head by head on the way in and out.
  bool release_rope_rows = false;
};

namespace tensor_table_terms {
using enum TensorId;
using enum TensorPart;
using enum Dim;
inline constexpr Init kOnes{InitKind::Ones}, kNormal{InitKind::Normal}, kResidual{InitKind::Residual}, kNone{};
constexpr Init linear(Dim fan_in) { return {InitKind::Linear, fan_in}; }
inline constexpr bool kRope = true;

// Rows in PyTorch's module order within each part; the weight file's order is
// the same rows part by part in kFileParts (tensor_table.cpp).
inline constexpr TensorRow kTensorTable[] = {
// id               part         ours                    MAPF-GPT                   release                                    shape          init
{FastTokEmb,      FastInput,   {"fast.tok_emb",        "transformer.wte.weight",  "fast_token_embedding.weight"},            {V, D},        kNormal},
{FastPosEmb,      FastInput,   {"fast.pos_emb",        "transformer.wpe.weight",  "fast_position_embedding.weight"},         {L, D},        kNormal},
{BlockLn1,        Backbone,    {"ln1.weight",          "ln_1.weight",             "ln_1.weight"},                            {D},           kOnes},
{BlockQkv,        Backbone,    {"attn.qkv.weight",     "attn.c_attn.weight",      "attn.c_attn.weight"},                     {D3, D},       kNormal},
{BlockProj,       Backbone,    {"attn.proj.weight",    "attn.c_proj.weight",      "attn.c_proj.weight"},                     {D, D},        kResidual},
{BlockLn2,        Backbone,    {"ln2.weight",          "ln_2.weight",             "ln_2.weight"},                            {D},           kOnes},
{BlockFc,         Backbone,    {"mlp.fc.weight",       "mlp.c_fc.weight",         "mlp.c_fc.weight"},                        {F, D},        kNormal},
{BlockFcProj,     Backbone,    {"mlp.proj.weight",     "mlp.c_proj.weight",       "mlp.c_proj.weight"},                      {D, F},        kResidual},
{BlockCausalMask, Backbone,    {nullptr,               "attn.bias",               "attn.bias"},                              {One, One, L, L}, kNone},  // nanoGPT's mask buffer (unused: non-causal)
{FastNorm,        FastOutput,  {"fast.ln_f.weight",    "transformer.ln_f.weight", "fast_norm.weight"},                       {D},           kOnes},
{TiedHead,        FastOutput,  {nullptr,               "lm_head.weight",          "lm_head.weight"},                         {V, D},        kNone},    // tied to the fast token embedding
{WorldTokEmb,     WorldInput,  {"world.tok_emb",       nullptr,                   "world_token_embedding.weight"},           {V, D},        kNormal},
{SreWeight,       WorldInput,  {"world.sre.weight",    nullptr,                   "world_position_encoding.linear.weight"},  {D, Sre},      linear(Sre)},
{SreBias,         WorldInput,  {"world.sre.bias",      nullptr,                   "world_position_encoding.linear.bias"},    {D},           linear(Sre)},
{SreTokenValues,  WorldInput,  {nullptr,               nullptr,                   "world_position_encoding.vocab_tensor"},   {V},           kNone},    // the release's token values (NaN: no number)
{WorldNorm1,      World,       {"norm1.weight",        nullptr,                   "ln1.weight"},                             {D},           kOnes},
{WorldQkv,        World,       {"attn.qkv.weight",     nullptr,                   "attn.qkv_proj.weight"},                   {D3, D},       linear(D), kRope},
{WorldQkvBias,    World,       {"attn.qkv.bias",       nullptr,                   "attn.qkv_proj.bias"},                     {D3},          linear(D), kRope},
{WorldProj,       World,       {"attn.proj.weight",    nullptr,                   "attn.out_proj.weight"},                   {D, D},        linear(D)},
{WorldProjBias,   World,       {"attn.proj.bias",      nullptr,                   "attn.out_proj.bias"},                     {D},           linear(D)},
{WorldRopeFreq,   World,       {nullptr,               nullptr,                   "attn.inv_freq"},                          {HalfHead},    kNone},    // checked against rope_base
{WorldNorm2,      World,       {"norm2.weight",        nullptr,                   "ln2.weight"},                             {D},           kOnes},
{WorldFc,         World,       {"mlp.fc.weight",       nullptr,                   "ff.feed.0.weight"},                       {F, D},        linear(D)},
{WorldFcBias,     World,       {"mlp.fc.bias",         nullptr,                   "ff.feed.0.bias"},                         {F},           linear(D)},
{WorldFcProj,     World,       {"mlp.proj.weight",     nullptr,                   "ff.feed.2.weight"},                       {D, F},        linear(F)},
{WorldFcProjBias, World,       {"mlp.proj.bias",       nullptr,                   "ff.feed.2.bias"},                         {D},           linear(F)},
{WorldNormF,      WorldOutput, {"world.norm_f.weight", nullptr,                   "world_norm.weight"},                      {D},           kOnes},
{WorldHead,       WorldOutput, {"world.head.weight",   nullptr,                   "world_head.weight"},                      {V, D},        linear(D)},
{WorldHeadBias,   WorldOutput, {"world.head.bias",     nullptr,                   "world_head.bias"},                        {V},           linear(D)},
};
}  // namespace tensor_table_terms
using tensor_table_terms::kTensorTable;

// The row of one id (the table is indexed by id: checked at compile time).
const TensorRow& tensor_row(TensorId id);
// The prefix of block `block`'s names in a naming: "backbone.3." / "transformer.h.3." /
// "shared_backbone.3.", "world.1." / "world_branch.1."; "" outside blocks.
std::string block_prefix(TensorPart part, Naming naming, int block);
// A tensor's full name; block is ignored outside the Backbone and World parts.
// Throws std::invalid_argument when the tensor has no name in that naming.
std::string tensor_name(TensorId id, int block = 0, Naming naming = Naming::Mapfw);
// The shape of a row for a configuration.
std::vector<int64_t> tensor_shape(const TensorRow& row, const ModelConfig& config);
int64_t tensor_numel(const TensorRow& row, const ModelConfig& config);
// One size of the shape column for a configuration (0 for Dim::None).
int64_t dim_size(Dim dim, const ModelConfig& config);
// A shape as errors print it: "[67,256]", "[]" for a scalar.
std::string shape_text(std::span<const int64_t> shape);

// One tensor of one model, as a format lists it.
struct TensorEntry {
  const TensorRow* row;
  int block;  // 0 outside blocks
  std::string name;
  std::vector<int64_t> shape;
};
// The tensors of `config` as `naming` lists them. Mapfw: the weight file's tensors
// in the file's order (the fast norm right after the fast embeddings), no buffers.
// MapfGpt, Release: the checkpoint's entries in PyTorch's module order (backbone
// blocks before the fast norm), buffers included, rows the format lacks left out.
// The world parts only when config.world.
std::vector<TensorEntry> tensor_entries(const ModelConfig& config, Naming naming);

// The floats the weight file holds for `config` (ModelConfig::parameter_count):
// the fast path's parts alone, or with the world parts too. Allocates nothing.
int64_t stored_parameter_count(const ModelConfig& config, bool with_world);

}  // namespace mapfw::model
