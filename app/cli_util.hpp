#pragma once
// Helpers shared by the subcommands: comma lists, progress lines, map loading.
#include <CLI/CLI.hpp>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "mapfw/core/grid.hpp"
#include "mapfw/core/limits.hpp"
#include "mapfw/core/map_spec.hpp"

namespace mapfw::app {

// The whole of `text` as a number by std::stoi / std::stod / std::stoull's rules, or
// nothing when it is not one, has characters after it, or does not fit the type.
std::optional<int> whole_int(const std::string& text);
std::optional<double> whole_double(const std::string& text);
std::optional<uint64_t> whole_uint64(const std::string& text);
std::optional<int64_t> whole_int64(const std::string& text);

// The items of a comma list, in order: "a,b,c" -> {"a", "b", "c"}. Every item must have text:
// an empty list ("") or an empty item (",a", "a,,b", "a,") is a usage error, CommandFailed with
// exit code 2 naming `what` and the whole list, so a typo never silently drops or adds an item.
// The commands' form of core's split_comma_list (solver names, families, budgets, solver
// parameters, and the items of parse_int_list).
std::vector<std::string> split_list(const std::string& text, const std::string& what);

// ---- Counts and ranges: one bound each, checked before anything is sized from it ----
// Every count, range and list a command takes is held to one of these (from core/limits.hpp), so
// that a value no input could justify (--seeds 0-2147483647, --count 2000000000, instance
// --agents 2147483647) is a usage error, exit 2, naming the option and the bound, never gigabytes
// allocated first; and --help states the bound ("INT in [1 - 100000]", "each 1..100000").
struct Bound {
  int64_t lo, hi;
  std::string text() const;  // "1..100000"
};
inline constexpr Bound kAgentsBound{1, kMaxAgents};          // agents of one episode
inline constexpr Bound kMapsBound{1, kMaxMaps};              // maps of one command or family
inline constexpr Bound kSeedCountBound{1, kMaxListEntries};  // --seeds S: seeds 0..S-1
inline constexpr Bound kSeedBound{0, INT32_MAX};             // one seed of a list or range
inline constexpr Bound kHorizonBound{1, kMaxHorizon};        // steps of one episode
inline constexpr int64_t kMaxListValues = kMaxListEntries;   // values of one list, ranges expanded

// A CLI11 check holding an integer option within `b` (shown in --help).
CLI::Range within(Bound b);
// `help` with the bound of a list's items and its length, for --help: "agent counts, e.g. 8,16
// (each 1..100000, at most 100000 values)".
std::string list_help(const std::string& help, Bound items);

// "8,16,32" -> {8, 16, 32}; "0-3" ranges allowed ("0-3,7" -> {0,1,2,3,7}). Every value lies within
// `items` and the list holds at most `max_values` values: a range is counted (in 64 bits) before it
// is expanded, so none is stored for a list that will be refused and no loop overflows at INT_MAX.
// Throws CommandFailed (exit 2) naming `what`, the item and the bound.
std::vector<int> parse_int_list(const std::string& text, const std::string& what,
                                Bound items = {INT32_MIN, INT32_MAX}, int64_t max_values = kMaxListValues);

// Option checks that say their bound in words: CLI11's PositiveNumber and NonNegativeNumber
// name theirs as "2.22507e-308 to 1.79769e+308".
CLI::Validator positive_number();      // "must be above 0"
CLI::Validator non_negative_number();  // "must be 0 or more"

// The name in `names` nearest to `typed` (edit distance), when it is near enough to be a likely
// typo ("evl" -> "eval"); "" otherwise.
std::string nearest_name(const std::string& typed, const std::vector<std::string>& names);

// A one-line progress indicator on stderr with the time left at the rate so far ("ETA 1m20s"):
// redrawn in place on a terminal (at most ten times a second, and always at the end); elsewhere
// (a log file) a line at every tenth of the work and at least every 5 seconds while updates come.
class ProgressLine {
 public:
  explicit ProgressLine(std::string label);
  // `extra` (e.g. a rate) is shown after the count.
  void update(size_t done, size_t total, const std::string& extra = "");
  // As update, with the share of the work done (0 to 1) given apart from the count shown: the
  // percentage, the ETA and the log's tenths follow `work` (e.g. the steps of episodes still
  // running, while `done` counts finished episodes).
  void update_work(double work, size_t done, size_t total, const std::string& extra = "");
  void finish();

 private:
  std::string label_;
  int last_decile_ = -1;
  bool terminal_ = false;  // stderr is one (asked once: updates come after every simulator step)
  bool drawn_ = false, ended_ = false;
  double start_s_ = 0, last_line_s_ = 0, last_draw_s_ = -1;
};

// One map of a .map or maps.yaml file given with option `option` (named in errors): the one
// called `name`, or the first when `name` is empty (--map-name). A file without maps or
// without that map is a usage error, CommandFailed with exit code 2.
MapSpec pick_map(const std::string& path, const std::string& option, const std::string& name);

// Maps named by --maps FILE (a .map or maps.yaml) or generated by --family/--count/--seed.
std::vector<MapSpec> load_or_generate_maps(const std::string& maps_path, const std::string& family, int count, uint64_t seed);

// The dataset commands' maps: the first `count` maps of `maps_file` (all when count <= 0), else
// `count` maps of each family of the comma list `families` from map seed `seed`. Throws
// CommandFailed (exit 2) for an unknown family or no maps.
std::vector<MapSpec> training_maps(const std::string& maps_file, const std::string& families, int count, uint64_t seed);

// The bytes of a file named on the command line by `option` (--spec, --maps, --model, ...). One
// that cannot be read is bad input, like a bad flag: CommandFailed (exit 2) naming the option and
// the file, "OPTION PATH: cannot open WHAT" ("the job spec", "the weight file"), or "is a
// directory, not a file".
std::string read_input_file(const std::string& option, const std::string& path, const std::string& what);

// A joint-action file: one line per step, either N digits "01234..." or N
// whitespace-separated actions 0-4; blank lines skipped. Throws InputError naming file and line.
std::vector<std::vector<Action>> read_joint_actions(const std::string& path, int agents);

}  // namespace mapfw::app
