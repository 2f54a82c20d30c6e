// Online expert rows through the tokens layer's RowStream.
#include "mapfw/train/stream_source.hpp"

#include <stdexcept>

namespace mapfw::train {

StreamRowSource::StreamRowSource(tokens::StreamOptions options, std::string name)
    : options_(std::move(options)), name_(std::move(name)), base_seed_(options_.seed) {
  start(base_seed_);
}

void StreamRowSource::start(uint64_t seed) {
  stream_.reset();  // joins the old workers before new ones start
  options_.seed = seed;
  stream_ = std::make_unique<tokens::RowStream>(options_);
}

void StreamRowSource::next(std::span<Row> out) {
  buffer_.clear();
  const size_t got = stream_->next(out.size(), buffer_);
  if (got < out.size()) throw std::runtime_error(name_ + ": the stream ran out of instances");
  for (size_t i = 0; i < out.size(); ++i) {
    const auto obs = buffer_.obs_row(i), next = buffer_.next_row(i);
    std::copy(obs.begin(), obs.end(), out[i].obs.begin());
    std::copy(next.begin(), next.end(), out[i].next.begin());
    out[i].action = buffer_.action[i];
  }
}

void StreamRowSource::restart_at(uint64_t rows_consumed) {
  start(rows_consumed == 0 ? base_seed_ : Rng::derive(base_seed_, rows_consumed));
}

std::string StreamRowSource::describe() const {
  std::string families, agents;
  for (const auto& f : options_.families) families += (families.empty() ? "" : ",") + f;
  for (int a : options_.agents) agents += (agents.empty() ? "" : ",") + std::to_string(a);
  return name_ + " (" + families + "; agents " + agents + "; LaCAM* " + std::to_string(static_cast<long>(options_.expert.time_ms)) +
         " ms; " + std::to_string(options_.threads) + " threads)";
}

}  // namespace mapfw::train
