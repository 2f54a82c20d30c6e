#pragma once
#include <condition_variable>
#include <map>
#include <mutex>
#include <string>

#include "mapfw/v1/service.grpc.pb.h"
#include "state.hpp"

namespace mapfw::server {

// The user-facing service: submit, inspect, cancel, watch jobs; read results; upload models.
class JobsService final : public v1::Jobs::Service {
 public:
  explicit JobsService(State& state) : state_(state) {}
  grpc::Status SubmitJob(grpc::ServerContext*, const v1::SubmitJobRequest*, v1::SubmitJobReply*) override;
  grpc::Status GetJob(grpc::ServerContext*, const v1::JobRef*, v1::JobStatus*) override;
  grpc::Status ListJobs(grpc::ServerContext*, const v1::ListJobsRequest*, v1::ListJobsReply*) override;
  grpc::Status CancelJob(grpc::ServerContext*, const v1::JobRef*, v1::JobStatus*) override;
  grpc::Status WatchJob(grpc::ServerContext*, const v1::WatchJobRequest*, grpc::ServerWriter<v1::JobStatus>*) override;
  grpc::Status QueryResults(grpc::ServerContext*, const v1::QueryResultsRequest*,
                            grpc::ServerWriter<v1::RowBatch>*) override;
  grpc::Status UploadModel(grpc::ServerContext*, grpc::ServerReader<v1::ModelChunk>*, v1::UploadModelReply*) override;

 private:
  // A WatchJob stream's place, counted per job and per client connection while it lasts.
  class WatchSlot;
  State& state_;
  std::mutex submit_mutex_;
  std::mutex watch_mutex_;
  std::map<int64_t, int> watchers_by_job_;
  std::map<std::string, int> watchers_by_client_;
  std::mutex upload_mutex_;
  std::condition_variable upload_cv_;
  int uploads_ = 0;
};

}  // namespace mapfw::server
