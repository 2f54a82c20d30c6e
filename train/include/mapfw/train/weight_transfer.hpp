#pragma once
// Copies between the torch network and the engine's weight file (docs/weights.md),
// tensor by tensor by name: torch's parameter names are the file's tensor names.
#include <string>

#include "mapfw/model/weights.hpp"
#include "mapfw/train/net.hpp"

namespace mapfw::train {

// Every parameter of `net` (moved to the CPU as float32) in the engine's format.
model::Weights to_weights(MapfWorldNet& net, const std::string& metadata = {});

// Loads `weights` into `net`. Throws mapfw::InputError naming `source` when the
// configurations differ (e.g. another vocabulary or width) or a tensor is missing.
void load_weights(MapfWorldNet& net, const model::Weights& weights, const std::string& source);

}  // namespace mapfw::train
