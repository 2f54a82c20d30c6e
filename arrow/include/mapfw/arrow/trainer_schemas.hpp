#pragma once
// The Arrow schemas of the field's trainers, and our expert shards written in them and
// read back (docs/interop.md, "Arrow datasets"):
//   mapf-world: the MAPF-World release's layout: train-00000.arrow, ... of 10,000
//               rows, schema obs fixed_size_list<int8>[256], next_obs
//               fixed_size_list<int8>[256], next_action int8; train.json (the
//               manifest its loader reads), episodes.jsonl, run.json.
//   mapf-gpt:   the columns MAPF-GPT's loader reads: input_tensors list<int8>
//               (256 per row), gt_actions int8, in chunk_0_part_00000.arrow, ...
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "mapfw/arrow/ipc.hpp"
#include "mapfw/tokens/shard.hpp"

namespace mapfw::arrow {

enum class TrainerSchema { MapfWorld, MapfGpt };
// "mapf-world" or "mapf-gpt"; throws std::invalid_argument otherwise.
TrainerSchema parse_trainer_schema(const std::string& name);
const char* schema_name(TrainerSchema s);
// The columns of the schema's Arrow files.
Schema schema_of(TrainerSchema s);
// Rows per file when none is given: the release's 10,000; MAPF-GPT's 2^21.
uint64_t default_rows_per_file(TrainerSchema s);
// Record batches hold at most this many rows (the export's memory bound).
inline constexpr uint64_t kMaxBatchRows = 1 << 16;

// What a dataset is read as, and the split its manifest declares: "train" for the rows a
// model trains on (mapfw train --shards), "val" for held-out rows (--val-shards). A manifest
// read as the other split is refused, so held-out rows never train by mistake and training
// rows never pass for held-out ones.
enum class Split { Train, Val };
const char* split_name(Split s);  // "train", "val"
Split parse_split(const std::string& name);  // throws std::invalid_argument for another name

struct ArrowExportOptions {
  TrainerSchema schema = TrainerSchema::MapfWorld;
  Split split = Split::Train;  // mapf-world: <split>-NNNNN.arrow files and a <split>.json manifest
  std::string out_dir;
  uint64_t rows_per_file = 0;   // 0: default_rows_per_file
  bool drop_remainder = false;  // drop the rows that would make the last file shorter
  std::string command;          // recorded in run.json
  std::function<void(uint64_t rows_done, uint64_t rows_total)> progress;  // after every shard block
};

struct ArrowExportSummary {
  uint64_t rows = 0, rows_dropped = 0, episodes = 0, bytes = 0;
  uint64_t rows_per_file = 0;
  std::vector<std::string> files;  // the .arrow files, in order
  std::vector<std::string> side_files;  // train.json, episodes.jsonl, run.json
};

// Streams the shards (in the given order, every block CRC- and content-checked)
// into Arrow files in `out_dir`; memory holds one shard block and one record
// batch. Refuses an `out_dir` that already holds .arrow files or a train.json,
// as a loader that globs *.arrow would mix old and new rows. Throws
// mapfw::InputError naming the shard file (or the output) that failed.
ArrowExportSummary export_arrow(const std::vector<std::string>& shard_paths, const ArrowExportOptions& options);

// One Arrow file of the MAPF-World schema (ours or the release's), read one
// record batch at a time into the shard row type (provenance columns zero).
class WorldArrowFile {
 public:
  // Opens and checks the schema; throws mapfw::InputError naming the file.
  explicit WorldArrowFile(std::string path);
  const std::string& path() const { return reader_.path(); }
  size_t batches() const { return reader_.batches(); }
  uint64_t batch_rows(size_t b) const { return static_cast<uint64_t>(reader_.batch_rows(b)); }
  uint64_t rows() const { return static_cast<uint64_t>(reader_.rows()); }
  // Token ids must lie in 0..66 and actions in 0..4 (as the release's loader requires).
  tokens::ShardRows read_batch(size_t b) const;

 private:
  FileReader reader_;
};

// The .arrow files of a MAPF-World dataset named by `path`, read as `split`: a
// manifest (train.json, val.json or any *.json of the release's form) that
// declares that split, a folder holding <split>.json, a folder of .arrow files
// (name order) without any manifest, or one .arrow file. Throws
// mapfw::InputError naming the path and what is wrong (a folder whose only
// manifest is another split's, a manifest of another split).
std::vector<std::string> world_arrow_files(const std::string& path, Split split = Split::Train);

// A release manifest: {"split": ..., "files": [names relative to it], "rows": N, ...}.
struct Manifest {
  std::string split;
  std::vector<std::string> files;  // resolved against the manifest's folder
  bool has_rows = false;
  uint64_t rows = 0;
};
Manifest read_manifest(const std::string& path);

}  // namespace mapfw::arrow
