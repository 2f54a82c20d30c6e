// The results JSON-lines codec: the bytes of a line are fixed (a rerun writes the same file),
// and every string, whatever its length or content, comes back as it went in.
#include <gtest/gtest.h>

#include <sstream>

#include "mapfw/core/errors.hpp"
#include "mapfw/eval/episode_results.hpp"

namespace mapfw::eval {
namespace {

SuiteRecord sample() {
  SuiteRecord r;
  r.suite = "s";
  r.family = "random";
  r.episode.solver = "pibt";
  r.episode.map_name = "m";
  r.episode.map_hash = 0xabcdef;
  r.episode.agents = 8;
  r.episode.seed = 3;
  r.episode.max_steps = 128;
  r.episode.metrics.csr = 1.0;
  r.episode.metrics.isr = 0.375;
  r.episode.metrics.soc = 100;
  r.episode.metrics.makespan = 20;
  r.episode.metrics.steps = 20;
  r.episode.metrics.wall_ms = 1.5;
  return r;
}

std::vector<SuiteRecord> read_back(const std::string& lines) {
  std::stringstream in(lines);
  return parse_results_jsonl(in, "r.jsonl");
}

TEST(EpisodeResults, LineBytesAreFixed) {
  EXPECT_EQ(suite_record_json(sample()),
            "{\"suite\":\"s\",\"family\":\"random\",\"solver\":\"pibt\",\"map\":\"m\",\"map_hash\":\"0000000000abcdef\","
            "\"agents\":8,\"seed\":3,\"max_steps\":128,\"instance_scheme\":\"pogema-numpy\",\"csr\":1,\"isr\":0.375,"
            "\"soc\":100,\"makespan\":20,\"steps\":20,\"wall_ms\":1.500,\"model_hash\":\"\"}");
  SuiteRecord third = sample();
  third.episode.metrics.isr = 1.0 / 3.0;
  third.episode.metrics.wall_ms = 0.12345;
  third.episode.error = "instance not buildable";
  const std::string line = episode_json(third.episode);
  EXPECT_NE(line.find("\"isr\":0.333333,"), std::string::npos) << line;
  EXPECT_NE(line.find("\"wall_ms\":0.123,"), std::string::npos) << line;
  EXPECT_EQ(line.substr(line.size() - 16), ",\"skipped\":true}") << line;
  EXPECT_EQ(line.rfind("{\"solver\":", 0), 0u) << line;  // no suite or family
}

TEST(EpisodeResults, EveryFieldRoundTrips) {
  SuiteRecord r = sample();
  r.episode.model_hash = std::string(64, 'f');
  r.episode.seed = 18446744073709551615ull;
  r.episode.metrics.soc = 9000000000L;
  SuiteRecord skipped = sample();
  skipped.episode.error = "instance not buildable";
  const auto rows = read_back(suite_record_json(r) + "\n" + episode_json(skipped.episode) + "\n");
  ASSERT_EQ(rows.size(), 2u);
  const EpisodeRecord& e = rows[0].episode;
  EXPECT_EQ(rows[0].suite, "s");
  EXPECT_EQ(rows[0].family, "random");
  EXPECT_EQ(e.solver, "pibt");
  EXPECT_EQ(e.model_hash, r.episode.model_hash);
  EXPECT_EQ(e.map_name, "m");
  EXPECT_EQ(e.map_hash, 0xabcdefu);
  EXPECT_EQ(e.agents, 8);
  EXPECT_EQ(e.seed, 18446744073709551615ull);
  EXPECT_EQ(e.max_steps, 128);
  EXPECT_EQ(e.instance_scheme, kInstanceScheme);
  EXPECT_DOUBLE_EQ(e.metrics.csr, 1.0);
  EXPECT_DOUBLE_EQ(e.metrics.isr, 0.375);
  EXPECT_EQ(e.metrics.soc, 9000000000L);
  EXPECT_EQ(e.metrics.makespan, 20);
  EXPECT_EQ(e.metrics.steps, 20);
  EXPECT_DOUBLE_EQ(e.metrics.wall_ms, 1.5);
  EXPECT_TRUE(e.error.empty());
  EXPECT_EQ(rows[1].suite, "");
  EXPECT_EQ(rows[1].family, "");
  EXPECT_EQ(rows[1].episode.error, "skipped");
}

TEST(EpisodeResults, StringsWithQuotesControlCharactersAndAnyLengthRoundTrip) {
  const std::string odd = std::string("a \"quoted\" \\ back\\slash\ttab\nnewline\r\x01\x1f end, é ✓");
  const std::string long_name = "maps/" + std::string(2000, 'x') + ".map";  // past the old 768-byte line
  SuiteRecord r = sample();
  r.suite = odd;
  r.family = odd + "f";
  r.episode.solver = "mapfw-slow:" + std::string(900, 'y') + odd;
  r.episode.model_hash = odd + "h";
  r.episode.map_name = long_name;
  r.episode.instance_scheme = odd + "i";
  const std::string line = suite_record_json(r);
  EXPECT_EQ(line.find('\n'), std::string::npos) << "one record, one line";
  EXPECT_GT(line.size(), 2900u);
  const auto rows = read_back(line + "\n" + line + "\n");
  ASSERT_EQ(rows.size(), 2u);
  for (const auto& back : rows) {
    EXPECT_EQ(back.suite, r.suite);
    EXPECT_EQ(back.family, r.family);
    EXPECT_EQ(back.episode.solver, r.episode.solver);
    EXPECT_EQ(back.episode.model_hash, r.episode.model_hash);
    EXPECT_EQ(back.episode.map_name, long_name);
    EXPECT_EQ(back.episode.instance_scheme, r.episode.instance_scheme);
    EXPECT_EQ(back.episode.metrics.soc, 100);  // the fields after the long ones are all there
  }
}

TEST(EpisodeResults, InvalidUtf8IsWrittenAsAReadableLine) {
  SuiteRecord r = sample();
  r.episode.map_name = std::string("ber\xfclin");  // Latin-1, not UTF-8
  const auto rows = read_back(suite_record_json(r) + "\n");
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].episode.map_name, "ber\xef\xbf\xbdlin");  // U+FFFD in its place
}

TEST(EpisodeResults, BadLinesNameSourceLineAndField) {
  try {
    read_back(suite_record_json(sample()) + "\n\n{\"solver\":\"x\",\"map\":\"m\",\"agents\":\"two\"}\n");
    FAIL() << "a wrongly typed field was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 3);
    EXPECT_NE(std::string(e.what()).find("r.jsonl"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("'agents'"), std::string::npos) << e.what();
  }
  EXPECT_THROW(read_back("[1, 2]\n"), InputError);
  EXPECT_THROW(read_results_jsonl("/no/such/results.jsonl"), InputError);
}

}  // namespace
}  // namespace mapfw::eval
