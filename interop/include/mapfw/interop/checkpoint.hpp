#pragma once
// PyTorch checkpoints of the field's networks <-> our weight file (docs/interop.md):
//   mapf-gpt    the dict MAPF-GPT's train.py saves: "model" (nanoGPT state dict,
//               keys maybe prefixed "_orig_mod." by torch.compile) and "model_args";
//               it imports as a fast-only model (the same network as our fast path).
//   mapf-world  the authors' release's format_version 3 dict: "model" holds the whole
//               network (backbone, fast head, SRE, world blocks and head).
// Every refusal is a mapfw::InputError naming the checkpoint and the tensor or field.
#include <string>
#include <vector>

#include "mapfw/model/weights.hpp"

namespace mapfw::interop {

enum class CheckpointFormat { MapfGpt, MapfWorld };

// "mapf-gpt" or "mapf-world"; throws std::invalid_argument otherwise.
CheckpointFormat parse_checkpoint_format(const std::string& name);
const char* checkpoint_format_name(CheckpointFormat format);

struct ImportOptions {
  std::string name;        // recorded in the weight file's metadata (default: the file's stem)
  int backbone_heads = 0;  // mapf-world only: heads of the shared backbone when the
                           // checkpoint cannot tell (0: from the release's presets)
};

struct Imported {
  model::Weights weights;
  std::vector<std::string> notes;  // what the user should know (e.g. buffers ignored)
};

Imported import_checkpoint(const std::string& path, CheckpointFormat format, const ImportOptions& options = {});

// Writes `weights` as a checkpoint the release's (torch.load with weights_only)
// or MAPF-GPT's loader accepts. Returns notes (e.g. the world branch left out of
// a mapf-gpt export). Throws mapfw::InputError when the model cannot be written
// in that format (a fast-only model to mapf-world).
std::vector<std::string> export_checkpoint(const model::Weights& weights, CheckpointFormat format,
                                           const std::string& path);

}  // namespace mapfw::interop
