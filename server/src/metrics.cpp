#include "metrics.hpp"

#include "mapfw/proto/security.hpp"

#include <prometheus/collectable.h>
#include <prometheus/counter.h>
#include <prometheus/exposer.h>
#include <prometheus/family.h>
#include <prometheus/registry.h>

#include <chrono>
#include <deque>
#include <map>
#include <mutex>

namespace mapfw::server {
namespace {

using prometheus::ClientMetric;
using prometheus::MetricFamily;
using prometheus::MetricType;

// The job label of every series (docs/deploy.md, "Metrics").
constexpr const char* kJobLabel = "mapfw_job";

int64_t now_ms() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

ClientMetric gauge(double value, std::vector<ClientMetric::Label> labels = {}) {
  ClientMetric m;
  m.label = std::move(labels);
  m.gauge.value = value;
  return m;
}

// Episodes stored over the last minute, for a throughput gauge that needs no PromQL.
class ThroughputWindow {
 public:
  void add(int64_t n) {
    std::lock_guard lock(mutex_);
    events_.push_back({now_ms(), n});
    trim();
  }
  double per_second() {
    std::lock_guard lock(mutex_);
    trim();
    int64_t total = 0;
    for (const auto& e : events_) total += e.second;
    return static_cast<double>(total) / (kWindowMs / 1000.0);
  }

 private:
  static constexpr int64_t kWindowMs = 60000;
  void trim() {
    const int64_t cutoff = now_ms() - kWindowMs;
    while (!events_.empty() && events_.front().first < cutoff) events_.pop_front();
  }
  std::mutex mutex_;
  std::deque<std::pair<int64_t, int64_t>> events_;
};

// Counters kept in the store, with the increments not written yet.
class PendingCounters {
 public:
  void add(const std::string& name, int64_t n) {
    std::lock_guard lock(mutex_);
    pending_[name] += n;
  }
  int64_t pending(const std::string& name) {
    std::lock_guard lock(mutex_);
    const auto it = pending_.find(name);
    return it == pending_.end() ? 0 : it->second;
  }
  void flush(storage::Store& store) {
    std::map<std::string, int64_t> batch;
    {
      std::lock_guard lock(mutex_);
      batch.swap(pending_);
    }
    for (auto it = batch.begin(); it != batch.end(); ++it) {
      try {
        store.add_counter(it->first, it->second);
      } catch (...) {
        // Not written (a full disk): kept for the next flush.
        std::lock_guard lock(mutex_);
        for (auto rest = it; rest != batch.end(); ++rest) pending_[rest->first] += rest->second;
        throw;
      }
    }
  }

 private:
  std::mutex mutex_;
  std::map<std::string, int64_t> pending_;
};

// Gauges computed from the store at scrape time.
class StoreCollector : public prometheus::Collectable {
 public:
  StoreCollector(storage::Store& store, ThroughputWindow& window, PendingCounters& pending, int lease_ms)
      : store_(store), window_(window), pending_(pending), lease_ms_(lease_ms) {}

  std::vector<MetricFamily> Collect() const override {
    std::vector<MetricFamily> out;
    // Labels: `mapfw_job`, never `job`, which is the scraping Prometheus's own target label
    // (a `job` label here would arrive renamed to `exported_job`).
    MetricFamily shards{"mapfw_shards", "Shards by job and state", MetricType::Gauge, {}};
    for (const auto& c : store_.shard_state_counts())
      shards.metric.push_back(gauge(static_cast<double>(c.count), {{kJobLabel, std::to_string(c.job_id)}, {"state", c.state}}));
    out.push_back(std::move(shards));

    out.push_back({"mapfw_rows_stored", "Episode rows in the results database", MetricType::Gauge,
                   {gauge(static_cast<double>(store_.total_rows()))}});

    // Per group of stored episodes: the mean, and the sum and count that let a dashboard
    // average groups weighted by their episodes (sum(csr_sum) / sum(episodes)).
    MetricFamily rate{"mapfw_success_rate", "Mean CSR by job, family, solver, model and agent count", MetricType::Gauge, {}};
    MetricFamily isr{"mapfw_isr", "Mean ISR by job, family, solver, model and agent count", MetricType::Gauge, {}};
    MetricFamily csr_sum{"mapfw_csr_sum", "Sum of CSR over the stored episodes of the group", MetricType::Gauge, {}};
    MetricFamily isr_sum{"mapfw_isr_sum", "Sum of ISR over the stored episodes of the group", MetricType::Gauge, {}};
    MetricFamily episodes{"mapfw_episodes", "Stored episodes by job, family, solver, model and agent count", MetricType::Gauge, {}};
    for (const auto& r : store_.success_rates()) {
      std::vector<ClientMetric::Label> labels = {
          {kJobLabel, std::to_string(r.job_id)}, {"family", r.family}, {"solver", r.solver},
          {"model", r.model_hash.empty() ? "none" : r.model_hash}, {"agents", std::to_string(r.agents)},
          {"instance_scheme", r.instance_scheme}};
      const double n = static_cast<double>(r.episodes);
      rate.metric.push_back(gauge(r.csr_sum / n, labels));
      isr.metric.push_back(gauge(r.isr_sum / n, labels));
      csr_sum.metric.push_back(gauge(r.csr_sum, labels));
      isr_sum.metric.push_back(gauge(r.isr_sum, labels));
      episodes.metric.push_back(gauge(n, labels));
    }
    for (auto* family : {&rate, &isr, &csr_sum, &isr_sum, &episodes}) out.push_back(std::move(*family));

    MetricFamily age{"mapfw_worker_heartbeat_age_seconds", "Seconds since each worker's last call", MetricType::Gauge, {}};
    int live = 0;
    const int64_t now = now_ms();
    for (const auto& w : store_.workers()) {
      const double seconds = static_cast<double>(now - w.last_heartbeat_ms) / 1000.0;
      if (now - w.last_heartbeat_ms <= lease_ms_) {
        ++live;
        age.metric.push_back(gauge(seconds, {{"worker", std::to_string(w.id)}, {"name", w.name}}));
      }
    }
    out.push_back(std::move(age));

    MetricFamily leases{"mapfw_leases", "Shards each worker holds, by job", MetricType::Gauge, {}};
    MetricFamily lease_age{"mapfw_lease_age_seconds", "Seconds since the oldest lease each worker holds was handed out",
                           MetricType::Gauge, {}};
    for (const auto& l : store_.lease_ages()) {
      std::vector<ClientMetric::Label> labels = {{kJobLabel, std::to_string(l.job_id)}, {"worker", std::to_string(l.worker_id)}};
      leases.metric.push_back(gauge(static_cast<double>(l.leases), labels));
      lease_age.metric.push_back(gauge(static_cast<double>(now - l.oldest_started_ms) / 1000.0, labels));
    }
    out.push_back(std::move(leases));
    out.push_back(std::move(lease_age));
    out.push_back({"mapfw_workers_live", "Workers heard from within one lease period", MetricType::Gauge, {gauge(live)}});
    out.push_back({"mapfw_throughput_episodes_per_second", "Episodes stored per second over the last minute",
                   MetricType::Gauge, {gauge(window_.per_second())}});
    out.push_back({"mapfw_duplicate_completions", "Late duplicate shard results dropped (since the database was created)",
                   MetricType::Gauge, {gauge(static_cast<double>(persistent("duplicate_completions")))}});
    out.push_back({"mapfw_store_row_changes", "Rows this coordinator process has written to its database",
                   MetricType::Gauge, {gauge(static_cast<double>(store_.row_changes()))}});
    out.push_back({"mapfw_unauthenticated_calls", "Calls refused for a missing or wrong token (since the database was created)",
                   MetricType::Gauge, {gauge(static_cast<double>(persistent("unauthenticated_calls")))}});
    return out;
  }

 private:
  int64_t persistent(const std::string& name) const { return store_.counter(name) + pending_.pending(name); }
  storage::Store& store_;
  ThroughputWindow& window_;
  PendingCounters& pending_;
  int lease_ms_;
};

}  // namespace

struct CoordinatorMetrics::Impl {
  storage::Store& store;
  ThroughputWindow window;
  std::shared_ptr<prometheus::Registry> registry = std::make_shared<prometheus::Registry>();
  std::shared_ptr<StoreCollector> collector;
  prometheus::Family<prometheus::Counter>& rpcs =
      prometheus::BuildCounter().Name("mapfw_rpc_calls_total").Help("RPCs received, by method").Register(*registry);
  prometheus::Family<prometheus::Counter>& refused = prometheus::BuildCounter()
                                                         .Name("mapfw_rpc_unauthenticated_total")
                                                         .Help("RPCs refused with UNAUTHENTICATED, by method")
                                                         .Register(*registry);
  prometheus::Family<prometheus::Counter>& completions = prometheus::BuildCounter()
                                                             .Name("mapfw_shard_completions_total")
                                                             .Help("Shard results received, by outcome")
                                                             .Register(*registry);
  prometheus::Counter& episodes = prometheus::BuildCounter()
                                      .Name("mapfw_episodes_stored_total")
                                      .Help("Episode rows stored by this coordinator process")
                                      .Register(*registry)
                                      .Add({});
  prometheus::Counter& expired = prometheus::BuildCounter()
                                     .Name("mapfw_leases_expired_total")
                                     .Help("Leases that expired and went back to the queue or failed")
                                     .Register(*registry)
                                     .Add({});
  std::unique_ptr<prometheus::Exposer> exposer;

  PendingCounters pending;

  Impl(storage::Store& s, int lease_ms)
      : store(s), collector(std::make_shared<StoreCollector>(s, window, pending, lease_ms)) {}
};

CoordinatorMetrics::CoordinatorMetrics(storage::Store& store, int lease_ms)
    : impl_(std::make_unique<Impl>(store, lease_ms)) {}
CoordinatorMetrics::~CoordinatorMetrics() = default;

void CoordinatorMetrics::serve(const std::string& address, const std::string& token) {
  impl_->exposer = std::make_unique<prometheus::Exposer>(address);
  if (!token.empty())
    impl_->exposer->RegisterAuth(
        [token](const std::string&, const std::string& password) { return proto::same_secret(password, token); },
        "mapfw");
  impl_->exposer->RegisterCollectable(impl_->registry);
  impl_->exposer->RegisterCollectable(impl_->collector);
}

int CoordinatorMetrics::port() const {
  if (!impl_->exposer) return 0;
  const auto ports = impl_->exposer->GetListeningPorts();
  return ports.empty() ? 0 : ports.front();
}

void CoordinatorMetrics::rpc(const char* method) { impl_->rpcs.Add({{"method", method}}).Increment(); }
void CoordinatorMetrics::unauthenticated(const char* method) {
  impl_->refused.Add({{"method", method}}).Increment();
  impl_->pending.add("unauthenticated_calls", 1);
}
void CoordinatorMetrics::count_persistent(const char* name, int64_t n) { impl_->pending.add(name, n); }
void CoordinatorMetrics::flush_counters() { impl_->pending.flush(impl_->store); }
void CoordinatorMetrics::completion(const char* outcome) { impl_->completions.Add({{"outcome", outcome}}).Increment(); }
void CoordinatorMetrics::episodes_stored(int64_t n) {
  impl_->episodes.Increment(static_cast<double>(n));
  impl_->window.add(n);
}
void CoordinatorMetrics::leases_expired(int n) {
  if (n > 0) impl_->expired.Increment(n);
}

}  // namespace mapfw::server
