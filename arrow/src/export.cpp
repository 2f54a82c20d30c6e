// Shards -> Arrow files of the trainers' schemas (mapf-world, mapf-gpt), streamed; see trainer_schemas.hpp.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <stdexcept>

#include "json_lite.hpp"
#include "mapfw/arrow/trainer_schemas.hpp"
#include "mapfw/core/atomic_file.hpp"
#include "mapfw/core/errors.hpp"
#include "mapfw/core/grid.hpp"
#include "mapfw/core/json_string.hpp"

namespace mapfw::arrow {

namespace fs = std::filesystem;
using tokens::kSeqLen;

TrainerSchema parse_trainer_schema(const std::string& name) {
  if (name == "mapf-world") return TrainerSchema::MapfWorld;
  if (name == "mapf-gpt") return TrainerSchema::MapfGpt;
  throw std::invalid_argument("unknown Arrow schema '" + name + "' (mapf-world or mapf-gpt)");
}

const char* schema_name(TrainerSchema s) { return s == TrainerSchema::MapfWorld ? "mapf-world" : "mapf-gpt"; }

Schema schema_of(TrainerSchema s) {
  if (s == TrainerSchema::MapfWorld) {
    return {fixed_list_field("obs", kSeqLen), fixed_list_field("next_obs", kSeqLen), int8_field("next_action")};
  }
  return {list_field("input_tensors"), int8_field("gt_actions")};
}

uint64_t default_rows_per_file(TrainerSchema s) { return s == TrainerSchema::MapfWorld ? 10000 : uint64_t{1} << 21; }

namespace {

void write_text_atomically(const fs::path& path, const std::string& text) { write_file_atomically(path, text); }

std::string file_name(TrainerSchema s, Split split, size_t index) {
  char name[64];
  if (s == TrainerSchema::MapfWorld) std::snprintf(name, sizeof name, "%s-%05zu.arrow", split_name(split), index);
  else std::snprintf(name, sizeof name, "chunk_0_part_%05zu.arrow", index);
  return name;
}

// run.json: what was exported from what, and whether the export finished (as
// the release's run directories record it).
std::string run_json(const ArrowExportOptions& o, const std::vector<std::string>& shards, uint64_t rows_per_file,
                     uint64_t episodes, const std::string& status, const std::string& error) {
  std::string j = "{\n  \"generator\": \"mapfw dataset export\",\n  \"schema\": " + json_string(schema_name(o.schema)) +
                  ",\n  \"split\": " + json_string(split_name(o.split)) + ",\n  \"command\": " + json_string(o.command) + ",\n  \"shards\": [";
  for (size_t i = 0; i < shards.size(); ++i) j += std::string(i ? ", " : "") + json_string(shards[i]);
  j += "],\n  \"total_episodes\": " + std::to_string(episodes) + ",\n  \"selected_episodes\": " + std::to_string(episodes) +
       ",\n  \"expert\": \"mapfw LaCAM* (see the shards' episode tables)\",\n  \"coordinate_encoding\": \"clip\",\n"
       "  \"rows_per_shard\": " + std::to_string(rows_per_file) +
       ",\n  \"terminal_padding\": false,\n  \"wait_downsampling\": false,\n  \"status\": " + json_string(status);
  if (!error.empty()) j += ",\n  \"error\": " + json_string(error);
  return j + "\n}\n";
}

// Rows gathered into one record batch, then written.
class BatchBuffer {
 public:
  BatchBuffer(TrainerSchema s, size_t capacity) : schema_(s) {
    obs_.resize(capacity * kSeqLen);
    if (s == TrainerSchema::MapfWorld) next_.resize(capacity * kSeqLen);
    action_.resize(capacity);
  }
  size_t size() const { return n_; }
  // Appends rows [first, first + count) of `rows`.
  void append(const tokens::ShardRows& rows, size_t first, size_t count) {
    std::copy_n(rows.obs.begin() + static_cast<std::ptrdiff_t>(first * kSeqLen), count * kSeqLen,
                obs_.begin() + static_cast<std::ptrdiff_t>(n_ * kSeqLen));
    if (schema_ == TrainerSchema::MapfWorld) {
      std::copy_n(rows.next_obs.begin() + static_cast<std::ptrdiff_t>(first * kSeqLen), count * kSeqLen,
                  next_.begin() + static_cast<std::ptrdiff_t>(n_ * kSeqLen));
    }
    std::copy_n(rows.action.begin() + static_cast<std::ptrdiff_t>(first), count,
                action_.begin() + static_cast<std::ptrdiff_t>(n_));
    n_ += count;
  }
  // Token ids 0..66 and actions 0..4 are the same bytes as uint8 and as int8.
  void write_to(FileWriter& w) {
    const std::span<const uint8_t> obs(obs_.data(), n_ * kSeqLen), act(action_.data(), n_);
    if (schema_ == TrainerSchema::MapfWorld) {
      w.write_batch(static_cast<int64_t>(n_), {obs, std::span<const uint8_t>(next_.data(), n_ * kSeqLen), act});
    } else {
      w.write_batch(static_cast<int64_t>(n_), {obs, act}, {static_cast<int32_t>(kSeqLen), 0});
    }
    n_ = 0;
  }

 private:
  TrainerSchema schema_;
  std::vector<uint8_t> obs_, next_, action_;
  size_t n_ = 0;
};

}  // namespace

ArrowExportSummary export_arrow(const std::vector<std::string>& shard_paths, const ArrowExportOptions& o) {
  if (shard_paths.empty()) throw std::invalid_argument("export_arrow: no shard files");
  std::vector<std::unique_ptr<tokens::ShardReader>> shards;
  uint64_t total = 0, episodes = 0;
  for (const auto& p : shard_paths) {
    shards.push_back(std::make_unique<tokens::ShardReader>(p));  // header, footer, tables checked
    total += shards.back()->rows();
    episodes += shards.back()->episodes().size();
  }
  ArrowExportSummary summary;
  const uint64_t per_file = o.rows_per_file ? o.rows_per_file : default_rows_per_file(o.schema);
  summary.rows_per_file = per_file;
  const uint64_t exported = o.drop_remainder ? total - total % per_file : total;
  if (exported == 0) {
    throw InputError(shard_paths.front(), 0,
                     total == 0 ? "the shards hold no rows"
                                : "fewer rows (" + std::to_string(total) + ") than one file of " +
                                      std::to_string(per_file) + ", and --drop-remainder drops them all");
  }
  const fs::path dir(o.out_dir);
  fs::create_directories(dir);
  for (const auto& entry : fs::directory_iterator(dir)) {
    const auto name = entry.path().filename().string();
    if (entry.path().extension() == ".arrow" || name == "train.json" || name == "val.json")
      throw InputError(entry.path().string(), 0, "the output folder already holds a dataset: remove it or choose another --out");
  }
  const fs::path run_path = dir / "run.json";
  write_text_atomically(run_path, run_json(o, shard_paths, per_file, episodes, "running", ""));

  try {
    const uint64_t batch_cap = std::min<uint64_t>(per_file, kMaxBatchRows);
    BatchBuffer batch(o.schema, static_cast<size_t>(batch_cap));
    std::unique_ptr<FileWriter> writer;
    uint64_t file_rows = 0, done = 0;
    const auto flush = [&] {
      if (batch.size() == 0) return;
      if (!writer) {
        summary.files.push_back((dir / file_name(o.schema, o.split, summary.files.size())).string());
        writer = std::make_unique<FileWriter>(summary.files.back(), schema_of(o.schema));
      }
      file_rows += batch.size();
      batch.write_to(*writer);
      if (file_rows == per_file) {
        writer->close();
        summary.bytes += writer->bytes_written();
        writer.reset();
        file_rows = 0;
      }
    };
    // Rows exported per episode (a global index over the shards, in order), for episodes.jsonl.
    std::vector<uint64_t> episode_rows(episodes, 0);
    uint64_t episode_base = 0;
    for (const auto& shard : shards) {
      for (size_t b = 0; b < shard->blocks() && done < exported; ++b) {
        const tokens::ShardRows rows = shard->read_block(b);  // CRC and content checked
        size_t at = 0;
        while (at < rows.size() && done < exported) {
          const uint64_t target = std::min<uint64_t>(batch_cap, per_file - file_rows);
          const size_t take = static_cast<size_t>(
              std::min<uint64_t>({target - batch.size(), rows.size() - at, exported - done}));
          batch.append(rows, at, take);
          for (size_t i = at; i < at + take; ++i) ++episode_rows[episode_base + rows.episode[i]];
          at += take;
          done += take;
          if (batch.size() == target) flush();
        }
        if (o.progress) o.progress(done, exported);
      }
      episode_base += shard->episodes().size();
    }
    flush();
    if (writer) {
      writer->close();
      summary.bytes += writer->bytes_written();
    }
    summary.rows = done;
    summary.rows_dropped = total - done;
    summary.episodes = episodes;

    // episodes.jsonl: one line per episode, as the release's ledger (here every
    // episode is solved: shards hold only replayed, solved plans).
    std::string ledger;
    uint64_t index = 0;
    for (const auto& shard : shards) {
      for (const tokens::ShardEpisode& e : shard->episodes()) {
        ledger += "{\"episode\": " + std::to_string(index) + ", \"environment\": {\"map_name\": " + json_string(e.map_name) +
                  ", \"num_agents\": " + std::to_string(e.agents) + ", \"seed\": " + std::to_string(e.seed) +
                  "}, \"status\": \"solved\", \"rows\": " + std::to_string(episode_rows[index]) +
                  ", \"steps\": " + std::to_string(e.steps) + ", \"instance\": " + json_string(e.instance) +
                  ", \"map_hash\": \"" + hash_hex(e.map_hash) + "\", \"soc\": " + std::to_string(e.soc) +
                  ", \"shard\": " + json_string(shard->path()) + "}\n";
        ++index;
      }
    }
    write_text_atomically(dir / "episodes.jsonl", ledger);
    summary.side_files.push_back((dir / "episodes.jsonl").string());
    if (o.schema == TrainerSchema::MapfWorld) {
      // The manifest the release's loader reads: split, files (relative), rows.
      std::string m = "{\n  \"split\": " + json_string(split_name(o.split)) + ",\n  \"files\": [";
      for (size_t i = 0; i < summary.files.size(); ++i)
        m += std::string(i ? ",\n    " : "\n    ") + json_string(fs::path(summary.files[i]).filename().string());
      m += "\n  ],\n  \"rows\": " + std::to_string(summary.rows) + ",\n  \"solved_episodes\": " + std::to_string(episodes) +
           ",\n  \"coordinate_encoding\": \"clip\"\n}\n";
      const std::string manifest = std::string(split_name(o.split)) + ".json";
      write_text_atomically(dir / manifest, m);
      summary.side_files.push_back((dir / manifest).string());
    }
  } catch (const std::exception& e) {
    // No half dataset is left behind: a loader that globs *.arrow would take it.
    for (const auto& f : summary.files) {
      std::error_code ec;
      fs::remove(f, ec);
    }
    write_text_atomically(run_path, run_json(o, shard_paths, per_file, episodes, "failed", e.what()));
    throw;
  }
  write_text_atomically(run_path, run_json(o, shard_paths, per_file, episodes, "completed", ""));
  summary.side_files.push_back(run_path.string());
  return summary;
}

}  // namespace mapfw::arrow
