#pragma once
// Training rows and where they come from. A row is (o_t, o_{t+1}, a_t) of one
// agent (SPEC §6); a RowSource hands them out in a deterministic order that can
// be restarted at any row count, which is what checkpoint resume needs.
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "mapfw/core/rng.hpp"
#include "mapfw/tokens/vocab.hpp"

namespace mapfw::train {

struct Row {
  tokens::Observation obs{};   // o_t
  tokens::Observation next{};  // o_{t+1}
  uint8_t action = 0;          // a_t, 0..4
};

class RowSource {
 public:
  virtual ~RowSource() = default;
  // Fills `out` with the next rows (blocking). Throws mapfw::InputError on bad data.
  virtual void next(std::span<Row> out) = 0;
  // Continues as if `rows_consumed` rows had been taken since construction.
  virtual void restart_at(uint64_t rows_consumed) = 0;
  virtual std::string describe() const = 0;
};

// Rows held in memory, handed out cyclically (tests, cached validation sets).
class MemoryRowSource : public RowSource {
 public:
  explicit MemoryRowSource(std::vector<Row> rows, std::string name = "memory");
  void next(std::span<Row> out) override;
  void restart_at(uint64_t rows_consumed) override { cursor_ = rows_consumed % rows_.size(); }
  std::string describe() const override;
  const std::vector<Row>& rows() const { return rows_; }

 private:
  std::vector<Row> rows_;
  std::string name_;
  uint64_t cursor_ = 0;
};

// Draws each row from `a` with probability `ratio_a`, otherwise from `b`
// (e.g. stored shards and the online expert stream), seeded. Rows are taken in
// blocks of `block` so that each source is read in large runs.
class MixedRowSource : public RowSource {
 public:
  MixedRowSource(std::unique_ptr<RowSource> a, std::unique_ptr<RowSource> b, double ratio_a, uint64_t seed,
                 int block = 64);
  void next(std::span<Row> out) override;
  void restart_at(uint64_t rows_consumed) override;
  std::string describe() const override;

 private:
  bool block_from_a(uint64_t block_index) const;
  std::unique_ptr<RowSource> a_, b_;
  double ratio_a_;
  uint64_t seed_;
  int block_;
  uint64_t consumed_ = 0;
};

// History dropout: each row, chosen with probability `p` by a hash of (seed, first_row + its
// index), gets the observer's own five history tokens in o_t replaced by `n` (no action), the
// token of an episode's first steps. A policy that sees its previous moves can learn to repeat
// them (copycat: in expert rows consecutive actions agree, most of all the waits at the goal),
// then, once a collision or a sampled wait puts a `w` there, keeps waiting next to a free path.
// Without its history half of the time it must read the cost-to-go. o_{t+1} is left as it is.
// By row position, so a resumed run drops the same rows.
void drop_own_history(std::span<Row> rows, double p, uint64_t seed, uint64_t first_row);

// Wait-history augmentation, aimed at the state drop_own_history's comment describes: each row
// where the observer stands alone (no neighbour slot filled), away from its goal, and moves is
// chosen with probability `p` (hash of seed and position, as above); its newest 1..5 history
// tokens in o_t (how many: from the same hash) become `w`. The expert's move does not depend on
// the observer's own past (the MAPF state is the positions), so the label stays right, and the
// rows show what the expert rows never do: an agent that waited, alone, then moves on.
void add_wait_history(std::span<Row> rows, double p, uint64_t seed, uint64_t first_row);

}  // namespace mapfw::train
