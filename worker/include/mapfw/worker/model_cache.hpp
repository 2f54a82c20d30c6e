#pragma once
// The worker's model files, named by SHA-256 in its cache folder: fetched from the
// coordinator once and checked against their hash; a file already in the cache is
// re-hashed once per process before it is trusted (the folder is plain, and other
// processes, a full disk or a user may have left it damaged).
#include <functional>
#include <mutex>
#include <set>
#include <string>

#include "mapfw/v1/service.grpc.pb.h"
#include "mapfw/worker/worker.hpp"

namespace mapfw::worker {

class ModelCache {
 public:
  // `options` (cache_dir, token, max_model_bytes, log) must outlive the cache.
  ModelCache(v1::Work::Stub& stub, const WorkerOptions& options) : stub_(stub), options_(options) {}
  // The local path of the model `sha256`; throws std::runtime_error when it cannot be had.
  std::string path(const std::string& sha256);

 private:
  void log(const std::string& line) const {
    if (options_.log) options_.log(line);
  }
  void fetch(const std::string& sha256, const std::string& path);

  v1::Work::Stub& stub_;
  const WorkerOptions& options_;
  std::mutex mutex_;  // one fetch or check at a time: two threads wanting one model fetch it once
  std::set<std::string> verified_;
};

}  // namespace mapfw::worker
