// Row sources that need nothing but memory: a cyclic in-memory set and a seeded mix of two sources.
#include "mapfw/train/rows.hpp"

#include <algorithm>
#include <stdexcept>

namespace mapfw::train {

MemoryRowSource::MemoryRowSource(std::vector<Row> rows, std::string name) : rows_(std::move(rows)), name_(std::move(name)) {
  if (rows_.empty()) throw std::invalid_argument(name_ + ": a row source needs at least one row");
}

void MemoryRowSource::next(std::span<Row> out) {
  for (auto& row : out) {
    row = rows_[cursor_];
    cursor_ = (cursor_ + 1) % rows_.size();
  }
}

void drop_own_history(std::span<Row> rows, double p, uint64_t seed, uint64_t first_row) {
  if (p <= 0) return;
  for (size_t i = 0; i < rows.size(); ++i) {
    if (Rng::unit(Rng::derive(seed, first_row + i)) >= p) continue;
    for (int j = 0; j < tokens::kHistoryLen; ++j) rows[i].obs[tokens::block_pos(0, tokens::kOffHistory + j)] = tokens::kTokNoAction;
  }
}

void add_wait_history(std::span<Row> rows, double p, uint64_t seed, uint64_t first_row) {
  using namespace tokens;
  if (p <= 0) return;
  for (size_t i = 0; i < rows.size(); ++i) {
    Observation& o = rows[i].obs;
    const bool alone = o[block_pos(1, kOffRelRow)] == kTokPad;
    const bool at_goal = o[block_pos(0, kOffGoalRow)] == kTokValueZero && o[block_pos(0, kOffGoalCol)] == kTokValueZero;
    if (!alone || at_goal || rows[i].action == 0) continue;
    const uint64_t h = Rng::derive(seed, first_row + i);
    if (Rng::unit(h) >= p) continue;
    const int waits = 1 + static_cast<int>(h % kHistoryLen);
    for (int j = kHistoryLen - waits; j < kHistoryLen; ++j) o[block_pos(0, kOffHistory + j)] = action_token(0);
  }
}

std::string MemoryRowSource::describe() const { return name_ + " (" + std::to_string(rows_.size()) + " rows)"; }

MixedRowSource::MixedRowSource(std::unique_ptr<RowSource> a, std::unique_ptr<RowSource> b, double ratio_a,
                               uint64_t seed, int block)
    : a_(std::move(a)), b_(std::move(b)), ratio_a_(ratio_a), seed_(seed), block_(block) {
  if (!a_ || !b_) throw std::invalid_argument("MixedRowSource needs two sources");
  if (!(ratio_a >= 0.0 && ratio_a <= 1.0)) throw std::invalid_argument("mix ratio must lie in [0, 1]");
  if (block <= 0) throw std::invalid_argument("mix block must be positive");
}

bool MixedRowSource::block_from_a(uint64_t block_index) const {
  // A hash of (seed, block) rather than a running generator: any block's source is
  // known without replaying the ones before it, so restart_at is exact.
  const uint64_t h = Rng::derive(seed_, block_index);
  return Rng::unit(h) < ratio_a_;
}

void MixedRowSource::next(std::span<Row> out) {
  size_t done = 0;
  while (done < out.size()) {
    const uint64_t block_index = consumed_ / block_;
    const uint64_t left_in_block = block_ - consumed_ % block_;
    const size_t take = std::min<size_t>(left_in_block, out.size() - done);
    (block_from_a(block_index) ? a_ : b_)->next(out.subspan(done, take));
    done += take;
    consumed_ += take;
  }
}

void MixedRowSource::restart_at(uint64_t rows_consumed) {
  uint64_t from_a = 0, from_b = 0;
  const uint64_t full_blocks = rows_consumed / block_;
  for (uint64_t i = 0; i < full_blocks; ++i) (block_from_a(i) ? from_a : from_b) += block_;
  (block_from_a(full_blocks) ? from_a : from_b) += rows_consumed % block_;
  a_->restart_at(from_a);
  b_->restart_at(from_b);
  consumed_ = rows_consumed;
}

std::string MixedRowSource::describe() const {
  return std::to_string(static_cast<int>(ratio_a_ * 100 + 0.5)) + "% " + a_->describe() + " + " +
         std::to_string(100 - static_cast<int>(ratio_a_ * 100 + 0.5)) + "% " + b_->describe();
}

}  // namespace mapfw::train
