// Reading MAPF-World Arrow datasets (ours or the release's): manifests, folders, files.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
#include <set>
#include <stdexcept>

#include "json_lite.hpp"
#include "mapfw/arrow/trainer_schemas.hpp"
#include "mapfw/core/errors.hpp"
#include "mapfw/core/foreign_text.hpp"

namespace mapfw::arrow {

namespace fs = std::filesystem;
using tokens::kSeqLen;

namespace {

// Names and types as the release's loader compares them (nullability and the
// list child's name are not part of what it checks here).
bool same_types(const Field& a, const Field& b) {
  if (a.name != b.name || a.kind != b.kind || a.list_size != b.list_size || a.children.size() != b.children.size())
    return false;
  for (size_t i = 0; i < a.children.size(); ++i) {
    if (a.children[i].kind != b.children[i].kind || a.children[i].list_size != b.children[i].list_size) return false;
  }
  return a.kind != TypeKind::Other;
}

}  // namespace

WorldArrowFile::WorldArrowFile(std::string path) : reader_(std::move(path)) {
  const Schema want = schema_of(TrainerSchema::MapfWorld);
  const Schema& got = reader_.schema();
  bool ok = got.size() == want.size();
  for (size_t i = 0; ok && i < want.size(); ++i) ok = same_types(got[i], want[i]);
  if (!ok) {
    std::string hint;
    for (const auto& f : got)
      if (f.name == "input_tensors") hint = " (this looks like a MAPF-GPT dataset: it has no next_obs, the world model's target)";
    throw InputError(reader_.path(), 0, "schema is {" + describe(got) + "}; a MAPF-World dataset has {" + describe(want) + "}" + hint);
  }
}

tokens::ShardRows WorldArrowFile::read_batch(size_t b) const {
  const Batch batch = reader_.read_batch(b);
  const auto n = static_cast<size_t>(batch.rows);
  tokens::ShardRows rows;
  rows.obs.assign(batch.columns[0].values.begin(), batch.columns[0].values.end());
  rows.next_obs.assign(batch.columns[1].values.begin(), batch.columns[1].values.end());
  rows.action.assign(batch.columns[2].values.begin(), batch.columns[2].values.end());
  rows.episode.assign(n, 0);
  rows.agent.assign(n, 0);
  rows.step.assign(n, 0);
  const auto where = [&](size_t r) { return "record batch " + std::to_string(b) + ", row " + std::to_string(r); };
  for (size_t i = 0; i < n * kSeqLen; ++i) {
    // int8 read as uint8: a negative id shows up as >= 128, outside the vocabulary too.
    if (rows.obs[i] >= tokens::kVocabSize)
      throw InputError(path(), 0, where(i / kSeqLen) + ": obs token " + std::to_string(static_cast<int8_t>(rows.obs[i])) +
                                      " outside 0..66");
    if (rows.next_obs[i] >= tokens::kVocabSize)
      throw InputError(path(), 0, where(i / kSeqLen) + ": next_obs token " +
                                      std::to_string(static_cast<int8_t>(rows.next_obs[i])) + " outside 0..66");
  }
  for (size_t r = 0; r < n; ++r) {
    if (rows.action[r] > 4)
      throw InputError(path(), 0, where(r) + ": next_action " + std::to_string(static_cast<int8_t>(rows.action[r])) +
                                      " outside 0..4");
  }
  return rows;
}

namespace {

// Digits only (no sign), within uint64.
std::optional<uint64_t> whole_uint64(const std::string& text) {
  if (text.empty() || text.size() > 20) return std::nullopt;
  uint64_t v = 0;
  for (const char c : text) {
    if (c < '0' || c > '9') return std::nullopt;
    if (__builtin_mul_overflow(v, 10, &v) || __builtin_add_overflow(v, static_cast<uint64_t>(c - '0'), &v))
      return std::nullopt;
  }
  return v;
}

}  // namespace

Manifest read_manifest(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, 0, "cannot open the manifest");
  const std::string text{std::istreambuf_iterator<char>(in), {}};
  const json::Value doc = json::parse(text, path);
  if (doc.type != json::Value::Type::Object) throw InputError(path, 0, "a manifest is a JSON object");
  Manifest m;
  const json::Value* split = doc.find("split");
  if (!split || split->type != json::Value::Type::String) throw InputError(path, 0, "field 'split': missing or not a string");
  m.split = split->string;
  const json::Value* files = doc.find("files");
  if (!files || files->type != json::Value::Type::Array || files->array.empty())
    throw InputError(path, 0, "field 'files': must be a non-empty list of file names");
  const fs::path base = fs::path(path).parent_path();
  std::set<std::string> seen;
  for (size_t i = 0; i < files->array.size(); ++i) {
    const json::Value& f = files->array[i];
    const std::string field = "field 'files'[" + std::to_string(i) + "]";
    if (f.type != json::Value::Type::String || f.string.empty()) throw InputError(path, 0, field + ": not a file name");
    const std::string shown = foreign_text(f.string);
    // A manifest names files of its own folder: an absolute path or a '..' would let a
    // downloaded dataset make the trainer read (and report on) any file of the machine.
    const fs::path named(f.string);
    if (named.has_root_name() || named.has_root_directory())
      throw InputError(path, 0, field + ": " + shown + " is an absolute path; a manifest names files inside its folder");
    for (const auto& part : named)
      if (part == "..") throw InputError(path, 0, field + ": " + shown + " leaves the manifest's folder ('..')");
    const fs::path file = (base / named).lexically_normal();
    if (file.extension() != ".arrow") throw InputError(path, 0, field + ": " + shown + " is not an .arrow file");
    if (!fs::is_regular_file(file)) throw InputError(path, 0, field + ": " + foreign_text(file.string()) + " does not exist");
    if (!seen.insert(fs::weakly_canonical(file).string()).second)
      throw InputError(path, 0, field + ": " + shown + " is listed twice");
    m.files.push_back(file.string());
  }
  if (const json::Value* rows = doc.find("rows")) {
    // Read from the literal, not the double: 2^64 or 1e400 as a double is no row count, and
    // converting one to uint64 is undefined.
    const std::optional<uint64_t> n = rows->type == json::Value::Type::Number && rows->integer
                                          ? whole_uint64(rows->text) : std::nullopt;
    if (!n)
      throw InputError(path, 0, "field 'rows': " + (rows->type == json::Value::Type::Number ? foreign_text(rows->text) : std::string("a non-number")) +
                                    " is not a row count (a whole number from 0 to 18446744073709551615)");
    m.has_rows = true;
    m.rows = *n;
  }
  return m;
}

namespace {

// A manifest's files, with its split checked against the one it is read as and its row
// count (where it states one) against its files.
std::vector<std::string> manifest_files(const std::string& path, Split split) {
  const Manifest m = read_manifest(path);
  if (m.split != split_name(split))
    throw InputError(path, 0, "field 'split': the manifest declares " + foreign_text(m.split) + " and is read as '" +
                                  split_name(split) + "' (mapfw train reads 'train' from --shards, 'val' from --val-shards)");
  if (m.has_rows) {
    uint64_t rows = 0;
    for (const auto& f : m.files) rows += static_cast<uint64_t>(FileReader(f).rows());
    if (rows != m.rows)
      throw InputError(path, 0, "field 'rows' says " + std::to_string(m.rows) + ", its files hold " + std::to_string(rows));
  }
  return m.files;
}

}  // namespace

const char* split_name(Split s) { return s == Split::Train ? "train" : "val"; }

Split parse_split(const std::string& name) {
  if (name == "train") return Split::Train;
  if (name == "val") return Split::Val;
  throw std::invalid_argument("unknown split '" + name + "' (train or val)");
}

std::vector<std::string> world_arrow_files(const std::string& path, Split split) {
  if (fs::is_directory(path)) {
    const fs::path manifest = fs::path(path) / (std::string(split_name(split)) + ".json");
    if (fs::exists(manifest)) return manifest_files(manifest.string(), split);
    const Split other = split == Split::Train ? Split::Val : Split::Train;
    if (const fs::path theirs = fs::path(path) / (std::string(split_name(other)) + ".json"); fs::exists(theirs))
      throw InputError(path, 0, "the folder's manifest is " + theirs.filename().string() + ", the '" + split_name(other) +
                                    "' split; it is read as '" + split_name(split) + "' (no " +
                                    manifest.filename().string() + ")");
    std::vector<std::string> files;
    for (const auto& entry : fs::directory_iterator(path))
      if (entry.is_regular_file() && entry.path().extension() == ".arrow") files.push_back(entry.path().string());
    if (files.empty())
      throw InputError(path, 0, "folder holds neither a " + manifest.filename().string() + " manifest nor .arrow files");
    std::sort(files.begin(), files.end());
    return files;
  }
  if (!fs::exists(path)) throw InputError(path, 0, "no such Arrow dataset file or folder");
  const auto ext = fs::path(path).extension();
  if (ext == ".json") return manifest_files(path, split);
  if (ext == ".arrow") return {path};
  throw InputError(path, 0, "not an Arrow dataset (a .arrow file, a train.json manifest, or a folder of them)");
}

}  // namespace mapfw::arrow
