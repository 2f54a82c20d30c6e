#pragma once
// The parameters a `mapfw dataset gen` folder was made with (DIR/manifest.json). Shards are
// skipped by file name on a resume, so a folder must only ever be resumed with the parameters
// that made its shards: other ones would "resume" into a mix, or skip everything and write
// nothing. The manifest is written before the first shard; a later run compares its own.
#include <string>
#include <utility>
#include <vector>

namespace mapfw::app {

// One parameter, named by the option that sets it ("--agents", "8,16").
struct DatasetParameter {
  std::string option;
  std::string value;
};

inline constexpr const char* kDatasetManifestName = "manifest.json";

// Makes `dir` this run's folder: a new or empty one gets the manifest; one whose manifest holds the
// same parameters is a resume. Refused (CommandFailed, exit 2) are a manifest that differs (the
// message names each differing option, the folder's value and this run's), an unreadable one,
// and shard files without a manifest (an older mapfw's folder: their parameters are unknown).
void claim_dataset_folder(const std::string& dir, const std::vector<DatasetParameter>& parameters);

}  // namespace mapfw::app
