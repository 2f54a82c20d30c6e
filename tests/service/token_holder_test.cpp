// One token holder against the coordinator (issue 30), over real loopback gRPC: the work it may
// queue, the WatchJob streams it may hold and the uploads it may run at once are bounded
// (ServerOptions), each refusal a RESOURCE_EXHAUSTED naming the bound; uploads stream to a
// file and still arrive whole.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <memory>
#include <thread>
#include <vector>

#include "mapfw/client/client.hpp"
#include "mapfw/core/sha256.hpp"
#include "mapfw/proto/security.hpp"
#include "eventually.hpp"
#include "service_test_util.hpp"

namespace {

namespace v1 = mapfw::v1;
using namespace std::chrono_literals;

const std::string kToken = "token-holder";

class TokenHolder : public mapfw::test::LoopbackCoordinatorTest {
 protected:
  grpc::Status submit(const v1::JobSpec& spec, int64_t* id = nullptr) {
    grpc::ClientContext c;
    call(c);
    v1::SubmitJobRequest req;
    *req.mutable_spec() = spec;
    v1::SubmitJobReply reply;
    const grpc::Status s = jobs_->SubmitJob(&c, req, &reply);
    if (id) *id = reply.job_id();
    return s;
  }
  std::filesystem::path models_dir() const { return dir_ / "coordinator.sqlite.files" / "models"; }
  static std::vector<std::string> files_in(const std::filesystem::path& dir) {
    std::vector<std::string> names;
    for (const auto& e : std::filesystem::directory_iterator(dir)) names.push_back(e.path().filename().string());
    std::sort(names.begin(), names.end());
    return names;
  }
  // A job of `shards` one-episode shards (no worker runs here: it stays queued).
  static v1::JobSpec job(int shards) { return mapfw::test::generated_job("random", 1, {2}, shards, {"greedy"}, 1); }
};

TEST_F(TokenHolder, QueuedJobsAndShardsAreBounded) {
  start(kToken, [](mapfw::server::ServerOptions& o) {
    o.max_queued_jobs = 2;
    o.max_queued_shards = 10;
  });
  ASSERT_TRUE(submit(job(4)).ok());
  const grpc::Status too_many_shards = submit(job(7));
  EXPECT_EQ(too_many_shards.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_NE(too_many_shards.error_message().find("max_queued_shards 10"), std::string::npos)
      << too_many_shards.error_message();
  int64_t second = 0;
  ASSERT_TRUE(submit(job(6), &second).ok());
  const grpc::Status too_many_jobs = submit(job(1));
  EXPECT_EQ(too_many_jobs.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_NE(too_many_jobs.error_message().find("max_queued_jobs 2"), std::string::npos) << too_many_jobs.error_message();
  // A cancelled job no longer counts.
  grpc::ClientContext c;
  call(c);
  v1::JobRef ref;
  ref.set_job_id(second);
  v1::JobStatus cancelled;
  ASSERT_TRUE(jobs_->CancelJob(&c, ref, &cancelled).ok());
  EXPECT_TRUE(submit(job(1)).ok());
}

TEST_F(TokenHolder, WatchersAreBoundedPerJobAndPerConnection) {
  start(kToken, [](mapfw::server::ServerOptions& o) {
    o.max_watchers_per_job = 2;
    o.max_watchers_per_client = 3;
  });
  int64_t a = 0, b = 0, c = 0;
  ASSERT_TRUE(submit(job(1), &a).ok());
  ASSERT_TRUE(submit(job(1), &b).ok());
  ASSERT_TRUE(submit(job(1), &c).ok());
  struct Watch {
    grpc::ClientContext context;
    std::unique_ptr<grpc::ClientReader<v1::JobStatus>> reader;
  };
  // Opens a watch and reads its first status; false when the coordinator refused it.
  auto watch = [&](int64_t job, std::vector<std::unique_ptr<Watch>>& held, grpc::Status* refusal = nullptr) {
    auto w = std::make_unique<Watch>();
    mapfw::proto::prepare_call(w->context, kToken, 60s);
    v1::WatchJobRequest req;
    req.set_job_id(job);
    req.set_interval_ms(50);
    w->reader = jobs_->WatchJob(&w->context, req);
    v1::JobStatus first;
    if (w->reader->Read(&first)) {
      held.push_back(std::move(w));
      return true;
    }
    const grpc::Status end = w->reader->Finish();
    if (refusal) *refusal = end;
    return false;
  };
  std::vector<std::unique_ptr<Watch>> held;
  ASSERT_TRUE(watch(a, held));
  ASSERT_TRUE(watch(a, held));
  grpc::Status refused;
  EXPECT_FALSE(watch(a, held, &refused));
  EXPECT_EQ(refused.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_NE(refused.error_message().find("max_watchers_per_job"), std::string::npos) << refused.error_message();
  ASSERT_TRUE(watch(b, held));  // the connection's third
  EXPECT_FALSE(watch(c, held, &refused));
  EXPECT_NE(refused.error_message().find("max_watchers_per_client"), std::string::npos) << refused.error_message();
  // A watch that ends gives its place back.
  held.front()->context.TryCancel();
  held.front()->reader->Finish();
  held.erase(held.begin());
  EXPECT_TRUE(mapfw::test::eventually([&] { return watch(c, held); }));
  for (auto& w : held) w->context.TryCancel();
  for (auto& w : held) w->reader->Finish();
}

TEST_F(TokenHolder, UploadsStreamToAFileAndWaitForTheirTurn) {
  start(kToken, [](mapfw::server::ServerOptions& o) { o.max_concurrent_uploads = 1; });
  // One upload held open: a second one waits for its turn (here until its deadline).
  grpc::ClientContext first;
  call(first);
  v1::UploadModelReply first_reply;
  auto writer = jobs_->UploadModel(&first, &first_reply);
  v1::ModelChunk part;
  part.set_data(std::string(1 << 20, 'x'));
  ASSERT_TRUE(writer->Write(part));
  // The first upload holds the turn once its first chunk has been read; a second one sent
  // before that could take it instead, so the wait is for the first one's file.
  ASSERT_TRUE(mapfw::test::eventually([&] {
    std::error_code ec;
    return std::filesystem::exists(models_dir(), ec) && !std::filesystem::is_empty(models_dir(), ec);
  }));
  {
    grpc::ClientContext waiting;
    mapfw::proto::prepare_call(waiting, kToken, 1s);
    v1::UploadModelReply reply;
    auto second = jobs_->UploadModel(&waiting, &reply);
    second->Write(part);
    second->WritesDone();
    EXPECT_EQ(second->Finish().error_code(), grpc::StatusCode::DEADLINE_EXCEEDED);
  }
  ASSERT_TRUE(writer->Write(part));
  writer->WritesDone();
  ASSERT_TRUE(writer->Finish().ok());
  EXPECT_EQ(first_reply.size(), 2 << 20);
  EXPECT_EQ(first_reply.sha256(), mapfw::sha256_hex(std::string(2 << 20, 'x')));
  // The temporary file became the model's file, named by its hash; the model is stored whole.
  EXPECT_EQ(files_in(models_dir()), std::vector<std::string>{first_reply.sha256()});
  grpc::ClientContext fetch;
  call(fetch);
  v1::FetchModelRequest req;
  req.set_sha256(first_reply.sha256());
  auto reader = work_->FetchModel(&fetch, req);
  std::string got;
  v1::ModelChunk chunk;
  while (reader->Read(&chunk)) got += chunk.data();
  ASSERT_TRUE(reader->Finish().ok());
  EXPECT_EQ(got, std::string(2 << 20, 'x'));
}

TEST_F(TokenHolder, RefusedAndCancelledUploadsLeaveNothingBehind) {
  start(kToken, [](mapfw::server::ServerOptions& o) {
    o.max_concurrent_uploads = 1;  // so each upload below starts only once the one before has ended
    o.max_model_bytes = 3 << 20;
  });
  v1::ModelChunk part;
  part.set_data(std::string(1 << 20, 'y'));
  const auto upload = [&](int chunks, const std::string& claimed, v1::UploadModelReply* reply) {
    grpc::ClientContext c;
    call(c);
    auto writer = jobs_->UploadModel(&c, reply);
    for (int k = 0; k < chunks; ++k) {
      v1::ModelChunk chunk = part;
      if (k + 1 == chunks) chunk.set_sha256(claimed);
      if (!writer->Write(chunk)) break;
    }
    writer->WritesDone();
    return writer->Finish();
  };
  v1::UploadModelReply reply;
  // Past max_model_bytes: refused at the chunk that would cross it, before it is written.
  const grpc::Status big = upload(4, "", &reply);
  EXPECT_EQ(big.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED) << big.error_message();
  EXPECT_NE(big.error_message().find("max_model_bytes"), std::string::npos) << big.error_message();
  // A hash that does not match what arrived.
  const grpc::Status wrong = upload(2, std::string(64, 'a'), &reply);
  EXPECT_EQ(wrong.error_code(), grpc::StatusCode::DATA_LOSS) << wrong.error_message();
  // Cancelled by the client halfway (the coordinator has read its first chunk, so it holds the turn).
  {
    grpc::ClientContext c;
    call(c);
    auto writer = jobs_->UploadModel(&c, &reply);
    ASSERT_TRUE(writer->Write(part));
    ASSERT_TRUE(mapfw::test::eventually([&] {
      std::error_code ec;
      return std::filesystem::exists(models_dir(), ec) && !std::filesystem::is_empty(models_dir(), ec);
    }));
    c.TryCancel();
    EXPECT_EQ(writer->Finish().error_code(), grpc::StatusCode::CANCELLED);
  }
  // The next upload gets the one turn only after the cancelled one has ended, its file removed.
  const grpc::Status good = upload(2, mapfw::sha256_hex(std::string(2 << 20, 'y')), &reply);
  ASSERT_TRUE(good.ok()) << good.error_message();
  EXPECT_EQ(files_in(models_dir()), std::vector<std::string>{reply.sha256()});
}

}  // namespace
