// Shards -> .npy columns; see npy_export.hpp.
#include "mapfw/tokens/npy_export.hpp"

#include <filesystem>
#include <memory>

#include "mapfw/core/atomic_file.hpp"
#include "mapfw/core/byte_io.hpp"
#include "mapfw/core/grid.hpp"
#include "mapfw/core/json_string.hpp"
#include "mapfw/tokens/shard.hpp"

namespace mapfw::tokens {
namespace {

// One output column: header first (the total row count is known from the
// shard headers), then the data block by block; committed (fsync, rename) at the end.
class NpyColumn {
 public:
  NpyColumn(const std::filesystem::path& path, const std::string& descr, const std::vector<uint64_t>& shape)
      : out_(path) {
    out_.write(npy_header(descr, shape));
  }
  template <class T>
  void write(const std::vector<T>& v) {
    if constexpr (sizeof(T) == 1) {
      out_.write(v.data(), v.size());
    } else {
      // Little-endian explicitly, whatever the host.
      std::vector<uint8_t> bytes(v.size() * sizeof(T));
      for (size_t i = 0; i < v.size(); ++i) store_le(bytes.data() + i * sizeof(T), v[i]);
      out_.write(bytes.data(), bytes.size());
    }
  }
  std::string finish() {
    out_.commit();
    return out_.path().string();
  }

 private:
  AtomicFile out_;
};

}  // namespace

std::string npy_header(const std::string& descr, const std::vector<uint64_t>& shape) {
  // Python tuple syntax: "(7,)" for one dimension, "(7, 256)" for two.
  std::string tuple;
  for (size_t i = 0; i < shape.size(); ++i) tuple += (i ? ", " : "") + std::to_string(shape[i]);
  if (shape.size() == 1) tuple += ",";
  std::string dict = "{'descr': '" + descr + "', 'fortran_order': False, 'shape': (" + tuple + "), }";
  // magic(6) + version(2) + length(2) + dict + padding + '\n', a multiple of 64.
  size_t total = 10 + dict.size() + 1;
  const size_t padded = (total + 63) / 64 * 64;
  dict.append(padded - total, ' ');
  dict += '\n';
  std::string h = "\x93NUMPY";
  h += static_cast<char>(1);
  h += static_cast<char>(0);
  h += static_cast<char>(dict.size() & 0xFF);
  h += static_cast<char>((dict.size() >> 8) & 0xFF);
  return h + dict;
}

NpyExportSummary export_npy(const std::vector<std::string>& shard_paths, const std::string& out_dir) {
  std::vector<std::unique_ptr<ShardReader>> shards;
  NpyExportSummary summary;
  for (const auto& p : shard_paths) {
    shards.push_back(std::make_unique<ShardReader>(p));
    summary.rows += shards.back()->rows();
    summary.episodes += shards.back()->episodes().size();
  }
  const std::filesystem::path dir(out_dir);
  std::filesystem::create_directories(dir);
  const uint64_t n = summary.rows;
  NpyColumn obs(dir / "obs.npy", "|u1", {n, kSeqLen}), next(dir / "next_obs.npy", "|u1", {n, kSeqLen});
  NpyColumn action(dir / "action.npy", "|u1", {n}), episode(dir / "episode.npy", "<u4", {n});
  NpyColumn agent(dir / "agent.npy", "<u2", {n}), step(dir / "step.npy", "<u2", {n});
  uint32_t episode_offset = 0;
  std::string episodes_json = "[\n";
  bool first = true;
  for (const auto& shard : shards) {
    for (size_t b = 0; b < shard->blocks(); ++b) {
      ShardRows rows = shard->read_block(b);
      for (uint32_t& e : rows.episode) e += episode_offset;
      obs.write(rows.obs), next.write(rows.next_obs), action.write(rows.action);
      episode.write(rows.episode), agent.write(rows.agent), step.write(rows.step);
    }
    for (const ShardEpisode& e : shard->episodes()) {
      episodes_json += std::string(first ? "" : ",\n") + "  {\"instance\": " + json_string(e.instance) +
                       ", \"map\": " + json_string(e.map_name) + ", \"map_hash\": \"" + hash_hex(e.map_hash) +
                       "\", \"seed\": " + std::to_string(e.seed) + ", \"agents\": " + std::to_string(e.agents) +
                       ", \"steps\": " + std::to_string(e.steps) + ", \"soc\": " + std::to_string(e.soc) +
                       ", \"shard\": " + json_string(shard->path()) + "}";
      first = false;
    }
    episode_offset += static_cast<uint32_t>(shard->episodes().size());
  }
  episodes_json += "\n]\n";
  for (NpyColumn* c : {&obs, &next, &action, &episode, &agent, &step}) summary.files.push_back(c->finish());
  const auto json_path = dir / "episodes.json";
  write_file_atomically(json_path, episodes_json);
  summary.files.push_back(json_path.string());
  return summary;
}

}  // namespace mapfw::tokens
