#pragma once
// Export of shards to NumPy `.npy` files (format 1.0), so that a PyTorch user
// loads each column with one `numpy.load`: obs.npy and next_obs.npy
// (uint8 [N,256]), action.npy (uint8 [N]), episode.npy (uint32 [N], index into
// episodes.json), agent.npy and step.npy (uint16 [N]), episodes.json.
#include <cstdint>
#include <string>
#include <vector>

namespace mapfw::tokens {

struct NpyExportSummary {
  uint64_t rows = 0;
  uint64_t episodes = 0;
  std::vector<std::string> files;
};

// Concatenates the shards in the given order into `out_dir` (created if
// missing); every block is CRC-checked on the way. Files appear atomically.
NpyExportSummary export_npy(const std::vector<std::string>& shard_paths, const std::string& out_dir);

// The header of an .npy file for a C-ordered array (exposed for tests).
std::string npy_header(const std::string& descr, const std::vector<uint64_t>& shape);

}  // namespace mapfw::tokens
