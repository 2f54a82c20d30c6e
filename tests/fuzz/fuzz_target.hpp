#pragma once
// What every libFuzzer target (tests/fuzz/fuzz_*.cpp) shares. A target feeds
// one input to one parser as the program would; the parser may refuse it, and
// a refusal is the expected outcome for most inputs. A crash, a sanitizer
// report, a leak, a hang or a blown memory limit is a bug (libFuzzer reports
// it and exits non-zero). With MAPFW_FUZZ_STRICT set, a refusal by any
// exception other than mapfw::InputError (or the types a target names) aborts
// too, so a campaign lists the errors that do not name their file and line.
// MAPFW_FUZZ_VERBOSE prints every refusal (to check that seeds are accepted).
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <string_view>

#include "mapfw/core/errors.hpp"

namespace mapfw::fuzz {

inline bool strict() {
  static const bool on = std::getenv("MAPFW_FUZZ_STRICT") != nullptr;
  return on;
}

inline void refused(const std::exception& e) {
  static const bool verbose = std::getenv("MAPFW_FUZZ_VERBOSE") != nullptr;
  if (verbose) std::fprintf(stderr, "refused: %s\n", e.what());
}

template <class... Allowed>
bool is_one_of(const std::exception& e) {
  return ((dynamic_cast<const Allowed*>(&e) != nullptr) || ...);
}

// Runs `parse`; InputError and the `Allowed` types are clean refusals.
template <class... Allowed, class F>
void refusals_allowed(F&& parse) {
  try {
    parse();
  } catch (const InputError& e) {
    refused(e);
  } catch (const std::exception& e) {
    refused(e);
    if constexpr (sizeof...(Allowed) > 0)
      if (is_one_of<Allowed...>(e)) return;
    if (strict()) {
      std::fprintf(stderr, "refused by an exception that is not an InputError: %s\n", e.what());
      std::abort();
    }
  }
}

inline std::string_view text_of(const uint8_t* data, size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

// The input as a file, for parsers that read a path: one per process, rewritten each run,
// in memory where the machine has /dev/shm (on ext4, rewriting a truncated file forces
// a flush to disk on close: a few ms a run, most of a file target's time).
inline std::string as_file(std::string_view bytes, const std::string& suffix) {
  struct Scratch {
    std::string dir;
    Scratch() {
      const char* tmp = std::getenv("TMPDIR");
      std::string base = tmp && *tmp ? tmp : access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp";
      dir = base + "/mapfw-fuzz-XXXXXX";
      if (!mkdtemp(dir.data())) std::abort();
    }
    ~Scratch() {
      std::error_code ignored;
      std::filesystem::remove_all(dir, ignored);
    }
  };
  static const Scratch scratch;
  const std::string& dir = scratch.dir;
  const std::string path = dir + "/input" + suffix;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out) std::abort();
  return path;
}

}  // namespace mapfw::fuzz
