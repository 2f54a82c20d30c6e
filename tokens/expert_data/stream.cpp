// RowStream: worker threads generate expert episodes into a bounded, ordered
// buffer; the consumer pulls rows in instance order (optionally shuffled
// through a seeded pool).
#include <algorithm>

#include "mapfw/core/generators.hpp"
#include "mapfw/core/rng.hpp"
#include "mapfw/tokens/expert_data.hpp"

namespace mapfw::tokens {
namespace {

// Moves row r of `rows` to the end of `out` and fills its place with the last row.
void take_row(ShardRows& rows, size_t r, ShardRows& out) {
  out.add(rows.obs_row(r), rows.next_row(r), rows.action[r], rows.episode[r], rows.agent[r], rows.step[r]);
  const size_t last = rows.size() - 1;
  if (r != last) {
    std::copy_n(rows.obs.begin() + last * kSeqLen, kSeqLen, rows.obs.begin() + r * kSeqLen);
    std::copy_n(rows.next_obs.begin() + last * kSeqLen, kSeqLen, rows.next_obs.begin() + r * kSeqLen);
    rows.action[r] = rows.action[last];
    rows.episode[r] = rows.episode[last];
    rows.agent[r] = rows.agent[last];
    rows.step[r] = rows.step[last];
  }
  rows.obs.resize(last * kSeqLen);
  rows.next_obs.resize(last * kSeqLen);
  rows.action.pop_back();
  rows.episode.pop_back();
  rows.agent.pop_back();
  rows.step.pop_back();
}

}  // namespace

RowStream::RowStream(StreamOptions options) : options_(std::move(options)) {
  if (options_.families.empty() || options_.agents.empty())
    throw std::invalid_argument("row stream: needs at least one map family and one agent count");
  for (const auto& f : options_.families) generate_family(f, 1, 0);  // unknown family: fail here, not in a worker
  rng_.reseed(Rng::derive(options_.seed, 0x5348554646ull));  // the shuffle's own stream
  for (int i = 0; i < std::max(1, options_.threads); ++i) workers_.emplace_back([this] { work(); });
}

RowStream::~RowStream() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  consumed_.notify_all();
  produced_.notify_all();
  for (auto& w : workers_) w.join();
}

void RowStream::work() {
  const size_t families = options_.families.size();
  for (;;) {
    uint64_t k;
    {
      std::unique_lock lock(mutex_);
      consumed_.wait(lock, [&] {
        return stop_ || ((options_.max_instances == 0 || next_task_ < options_.max_instances) &&
                         next_task_ < next_instance_ + options_.max_pending_episodes);
      });
      if (stop_) return;
      k = next_task_++;
    }
    // Instance k: its family, map seed and instance seed depend only on (seed, k).
    const std::string& family = options_.families[k % families];
    const int agents = options_.agents[(k / families) % options_.agents.size()];
    const uint64_t map_seed = Rng::derive(options_.seed, 2 * k) & 0xFFFFFFFFull;
    const uint64_t inst_seed = Rng::derive(options_.seed, 2 * k + 1) & 0xFFFFFFFFull;
    auto ep = std::make_shared<EpisodeRows>();
    try {
      const MapSpec map = generate_family(family, 1, map_seed).front();
      *ep = expert_episode(map, agents, inst_seed, options_.horizon, options_.expert, distances_);
    } catch (const std::exception& e) {
      ep->status = std::string("error: ") + e.what();
    }
    {
      std::lock_guard lock(mutex_);
      ready_[k] = std::move(ep);
    }
    produced_.notify_all();
  }
}

bool RowStream::refill() {
  std::shared_ptr<EpisodeRows> ep;
  uint64_t k;
  {
    std::unique_lock lock(mutex_);
    if (options_.max_instances != 0 && next_instance_ >= options_.max_instances) return false;
    produced_.wait(lock, [&] { return ready_.count(next_instance_) != 0; });
    k = next_instance_++;
    ep = std::move(ready_[k]);
    ready_.erase(k);
    if (!ep->ok()) ++unsolved_;
  }
  consumed_.notify_all();
  if (ep->ok()) {
    for (uint32_t& e : ep->rows.episode) e = static_cast<uint32_t>(k);
    pool_.append(ep->rows);
  }
  return true;
}

size_t RowStream::next(size_t n, ShardRows& out) {
  size_t taken = 0;
  if (options_.shuffle_rows == 0) {
    while (taken < n) {
      if (pool_pos_ == pool_.size()) {
        pool_.clear();
        pool_pos_ = 0;
        if (!refill()) break;
        continue;
      }
      const size_t r = pool_pos_++;
      out.add(pool_.obs_row(r), pool_.next_row(r), pool_.action[r], pool_.episode[r], pool_.agent[r], pool_.step[r]);
      ++taken;
    }
    return taken;
  }
  bool exhausted = false;
  while (taken < n) {
    while (!exhausted && pool_.size() < options_.shuffle_rows) exhausted = !refill();
    if (pool_.size() == 0) break;
    take_row(pool_, static_cast<size_t>(rng_.below(pool_.size())), out);
    ++taken;
  }
  return taken;
}

}  // namespace mapfw::tokens
