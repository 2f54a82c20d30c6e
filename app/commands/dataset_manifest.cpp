#include "dataset_manifest.hpp"

#include <filesystem>
#include <fstream>
#include <iterator>

#include <nlohmann/json.hpp>

#include "command_registry.hpp"
#include "mapfw/core/atomic_file.hpp"

namespace mapfw::app {
namespace {

namespace fs = std::filesystem;
constexpr const char* kFormat = "mapfw-dataset/1";

bool holds_shards(const fs::path& dir) {
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec))
    if (entry.path().extension() == ".mapfw") return true;
  return false;
}

}  // namespace

void claim_dataset_folder(const std::string& dir, const std::vector<DatasetParameter>& parameters) {
  const fs::path manifest = fs::path(dir) / kDatasetManifestName;
  nlohmann::json mine = nlohmann::json::object();
  for (const auto& p : parameters) mine[p.option] = p.value;
  std::error_code ec;
  if (!fs::exists(manifest, ec)) {
    if (fs::is_directory(dir, ec) && holds_shards(dir))
      throw CommandFailed("--out " + dir + ": holds shard files but no " + kDatasetManifestName +
                              " (an older mapfw's folder?), so their parameters are unknown and a resume could mix "
                              "them with these; give a new --out folder", ExitCode::Usage);
    fs::create_directories(dir);
    write_file_atomically(manifest, nlohmann::json{{"format", kFormat}, {"parameters", mine}}.dump(2) + "\n");
    return;
  }
  std::ifstream in(manifest);
  const std::string text{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  nlohmann::json theirs;
  try {
    const nlohmann::json j = nlohmann::json::parse(text);
    if (!j.is_object() || j.value("format", "") != kFormat || !j.contains("parameters") || !j["parameters"].is_object())
      throw std::runtime_error("not a " + std::string(kFormat) + " manifest");
    theirs = j["parameters"];
  } catch (const std::exception& e) {
    throw CommandFailed(manifest.string() + ": " + e.what(), ExitCode::Usage);
  }
  std::string differences;
  auto differ = [&](const std::string& option, const std::string& there, const std::string& here) {
    differences += "\n  " + option + ": " + there + " in the folder, " + here + " now";
  };
  for (const auto& p : parameters) {
    const auto it = theirs.find(p.option);
    const std::string there = it == theirs.end() ? "(not set)" : it->is_string() ? it->get<std::string>() : it->dump();
    if (there != p.value) differ(p.option, there, p.value);
  }
  for (const auto& [option, value] : theirs.items())
    if (!mine.contains(option)) differ(option, value.is_string() ? value.get<std::string>() : value.dump(), "(not set)");
  if (!differences.empty())
    throw CommandFailed("--out " + dir + " holds shards of other parameters (" + manifest.string() +
                            "); a resume needs the same ones, or give a new --out folder:" + differences, ExitCode::Usage);
}

}  // namespace mapfw::app
