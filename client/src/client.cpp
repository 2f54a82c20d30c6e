#include "mapfw/client/client.hpp"

#include <fstream>
#include <thread>

#include "mapfw/core/sha256.hpp"

namespace mapfw::client {
namespace {

void check(const grpc::Status& status, const char* what) {
  if (!status.ok()) throw RpcError(std::string(what) + ": " + status.error_message(), status.error_code());
}

}  // namespace

ExitCode exit_code_for(grpc::StatusCode code) {
  switch (code) {
    case grpc::StatusCode::OK: return ExitCode::Ok;
    case grpc::StatusCode::UNAVAILABLE:
    case grpc::StatusCode::DEADLINE_EXCEEDED: return ExitCode::Unreachable;
    case grpc::StatusCode::UNAUTHENTICATED:
    case grpc::StatusCode::PERMISSION_DENIED: return ExitCode::Refused;
    case grpc::StatusCode::NOT_FOUND: return ExitCode::NoSuchJob;
    case grpc::StatusCode::INVALID_ARGUMENT: return ExitCode::InvalidSpec;
    default: return ExitCode::Failed;
  }
}

bool job_finished(v1::JobState state) { return state == v1::DONE || state == v1::FAILED || state == v1::CANCELLED; }

Client::Client(ClientOptions options)
    : options_(std::move(options)), stub_(v1::Jobs::NewStub(proto::make_channel(options_.coordinator, options_.tls))) {}

void Client::prepare(grpc::ClientContext& context, int timeout_ms) const {
  proto::prepare_call(context, options_.token, std::chrono::milliseconds(timeout_ms > 0 ? timeout_ms : options_.timeout_ms));
}

v1::SubmitJobReply Client::submit(const v1::JobSpec& spec) {
  grpc::ClientContext context;
  prepare(context);
  v1::SubmitJobRequest request;
  *request.mutable_spec() = spec;
  v1::SubmitJobReply reply;
  check(stub_->SubmitJob(&context, request, &reply), "submit");
  return reply;
}

v1::JobStatus Client::get(int64_t job_id) {
  grpc::ClientContext context;
  prepare(context);
  v1::JobRef request;
  request.set_job_id(job_id);
  v1::JobStatus reply;
  check(stub_->GetJob(&context, request, &reply), "status");
  return reply;
}

std::vector<v1::JobStatus> Client::list(int limit) {
  grpc::ClientContext context;
  prepare(context);
  v1::ListJobsRequest request;
  request.set_limit(limit);
  v1::ListJobsReply reply;
  check(stub_->ListJobs(&context, request, &reply), "list");
  return {reply.jobs().begin(), reply.jobs().end()};
}

v1::JobStatus Client::cancel(int64_t job_id) {
  grpc::ClientContext context;
  prepare(context);
  v1::JobRef request;
  request.set_job_id(job_id);
  v1::JobStatus reply;
  check(stub_->CancelJob(&context, request, &reply), "cancel");
  return reply;
}

v1::JobStatus Client::watch(int64_t job_id, int interval_ms, const std::function<void(const v1::JobStatus&)>& on_update) {
  // A watch lasts as long as the job; each stream is bounded (one hour) and
  // re-opened, so a coordinator restart only costs a reconnect.
  v1::JobStatus last;
  while (true) {
    grpc::ClientContext context;
    prepare(context, 3600 * 1000);
    v1::WatchJobRequest request;
    request.set_job_id(job_id);
    request.set_interval_ms(interval_ms);
    auto reader = stub_->WatchJob(&context, request);
    v1::JobStatus status;
    while (reader->Read(&status)) {
      last = status;
      if (on_update) on_update(status);
    }
    const auto result = reader->Finish();
    if (job_finished(last.state())) return last;
    if (!result.ok() && result.error_code() != grpc::StatusCode::UNAVAILABLE &&
        result.error_code() != grpc::StatusCode::DEADLINE_EXCEEDED)
      check(result, "watch");
    if (!result.ok()) std::this_thread::sleep_for(std::chrono::milliseconds(500));
  }
}

std::vector<v1::EpisodeRow> Client::results(int64_t job_id) {
  grpc::ClientContext context;
  prepare(context, 600 * 1000);
  v1::QueryResultsRequest request;
  request.set_job_id(job_id);
  auto reader = stub_->QueryResults(&context, request);
  std::vector<v1::EpisodeRow> rows;
  v1::RowBatch batch;
  while (reader->Read(&batch))
    for (const auto& r : batch.rows()) rows.push_back(r);
  check(reader->Finish(), "results");
  return rows;
}

v1::UploadModelReply Client::upload_model(const std::string& path) {
  const std::string hash = sha256_file(path).sha256_hex;
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open");
  grpc::ClientContext context;
  prepare(context, 600 * 1000);
  v1::UploadModelReply reply;
  auto writer = stub_->UploadModel(&context, &reply);
  std::string buf(1 << 20, '\0');
  bool ok = true;
  while (ok && in) {
    in.read(buf.data(), static_cast<std::streamsize>(buf.size()));
    v1::ModelChunk chunk;
    chunk.set_data(buf.data(), static_cast<size_t>(in.gcount()));
    if (!in) chunk.set_sha256(hash);
    ok = writer->Write(chunk);
  }
  writer->WritesDone();
  check(writer->Finish(), "upload model");
  return reply;
}

}  // namespace mapfw::client
