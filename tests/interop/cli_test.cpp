// `mapfw model import / export / forward` and the fast-only refusals, run as a user would.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli_runner.hpp"
#include "mapfw/model/engine.hpp"
#include "mapfw/tokens/sre.hpp"

namespace mapfw {
namespace {

using test::run_mapfw;

// Token lines with a little structure, and the same observations as bytes.
std::vector<uint8_t> write_tokens(const std::string& path, int n) {
  std::vector<uint8_t> all;
  std::ofstream out(path);
  for (int i = 0; i < n; ++i) {
    for (int p = 0; p < 256; ++p) {
      const uint8_t t = p >= 251 ? 66 : static_cast<uint8_t>((p * 31 + i * 17 + p * i) % 67);
      all.push_back(t);
      out << (p ? " " : "") << int{t};
    }
    out << "\n";
  }
  return all;
}

std::vector<std::vector<double>> numbers_after(const std::string& out, const std::string& key) {
  std::vector<std::vector<double>> rows;
  std::istringstream lines(out);
  std::string line;
  while (std::getline(lines, line)) {
    const size_t at = line.find("\"" + key + "\":[");
    if (at == std::string::npos) continue;
    std::istringstream v(line.substr(at + key.size() + 4, line.find(']', at) - at - key.size() - 4));
    std::vector<double> row;
    std::string x;
    while (std::getline(v, x, ',')) row.push_back(std::stod(x));
    rows.push_back(row);
  }
  return rows;
}

TEST(InteropCli, ImportExportAndForwardAgreeWithTheEngine) {
  test::TempDir d;
  const std::string ours = d.file("world.mapfw");
  ASSERT_EQ(run_mapfw("model init --config tiny --seed 11 -o " + ours).code, 0);
  // Ours -> the release's format -> ours again: the same tensors, so the same SHA-256 as a re-write.
  auto r = run_mapfw("model export --to mapf-world " + ours + " --out " + d.file("world.pt"));
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("not one of the release's presets"), std::string::npos) << r.out;
  r = run_mapfw("model import --from mapf-world " + d.file("world.pt") + " --out " + d.file("back.mfw"));
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("world 1x2"), std::string::npos) << r.out;
  r = run_mapfw("model export --to mapf-gpt " + ours + " --out " + d.file("gpt.pt"));
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("world branch is not part of a MAPF-GPT network"), std::string::npos) << r.out;
  r = run_mapfw("model import --from mapf-gpt " + d.file("gpt.pt") + " --out " + d.file("gpt.mfw") + " --name tiny-gpt");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("world none"), std::string::npos) << r.out;
  r = run_mapfw("model info " + d.file("gpt.mfw"));
  EXPECT_NE(r.out.find("\"name\": \"tiny-gpt\""), std::string::npos) << r.out;

  const std::vector<uint8_t> tokens = write_tokens(d.file("obs.txt"), 6);
  auto engine = model::load_engine(d.file("back.mfw"), {.threads = 1});
  std::vector<float> fast(6 * 5), world(6 * 256 * 67), sre(6 * 768);
  for (int i = 0; i < 6; ++i)
    tokens::sre_features(std::span(tokens).subspan(i * 256, 256), std::span(sre).subspan(i * 768, 768));
  engine->hybrid(tokens, sre, fast, world);
  r = test::run_mapfw_split("model forward --model " + d.file("back.mfw") + " --tokens " + d.file("obs.txt") + " --world --json --threads 1");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto got_fast = numbers_after(r.out, "fast"), got_world = numbers_after(r.out, "world_argmax");
  ASSERT_EQ(got_fast.size(), 6u) << r.out;
  ASSERT_EQ(got_world.size(), 6u) << r.out;
  for (int i = 0; i < 6; ++i) {
    ASSERT_EQ(got_fast[i].size(), 5u);
    for (int a = 0; a < 5; ++a) EXPECT_EQ(static_cast<float>(got_fast[i][a]), fast[i * 5 + a]) << i << " " << a;
    ASSERT_EQ(got_world[i].size(), 256u);
    for (int p = 0; p < 256; ++p) {
      const float* row = world.data() + (i * 256 + p) * 67;
      EXPECT_EQ(got_world[i][p], std::max_element(row, row + 67) - row);
    }
  }
  // The fast-only import gives the same fast logits as ours (its fast path, bit for bit;
  // one thread in both, so that the products are tiled alike).
  r = test::run_mapfw_split("model forward --model " + d.file("gpt.mfw") + " --tokens " + d.file("obs.txt") + " --json --threads 1");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto gpt_fast = numbers_after(r.out, "fast");
  ASSERT_EQ(gpt_fast.size(), 6u);
  for (int i = 0; i < 6; ++i)
    for (int a = 0; a < 5; ++a) EXPECT_EQ(static_cast<float>(gpt_fast[i][a]), fast[i * 5 + a]);
  EXPECT_EQ(r.out.find("world_argmax"), std::string::npos);
}

// `mapfw tokens --json` writes what `mapfw model forward` reads: its JSON lines, from a file or
// piped into `--tokens -`, give the same logits, byte for byte, as the same ids as token lines.
TEST(InteropCli, ForwardReadsWhatTokensJsonWrites) {
  test::TempDir d;
  const std::string m = d.file("m.mfw");
  ASSERT_EQ(run_mapfw("model init --config tiny --seed 5 -o " + m).code, 0);
  const std::string maps = std::string(MAPFW_SHARED_DIR) + "/data/maps/random/maps.yaml";
  const auto tokens_of = [&](int agent) {
    return "tokens --map " + maps + " --agents 16 --seed 1 --step 2 --agent " + std::to_string(agent) + " --json";
  };
  std::string json_lines, token_lines;
  for (int agent = 0; agent < 4; ++agent) {
    const auto r = test::run_mapfw_split(tokens_of(agent));
    ASSERT_EQ(r.code, 0) << r.err;
    json_lines += r.out;
    // The same ids as a token line, read here from the JSON on their own.
    const auto j = nlohmann::json::parse(r.out);
    ASSERT_EQ(j.at("tokens").size(), 256u) << r.out;
    for (size_t p = 0; p < 256; ++p) token_lines += (p ? " " : "") + std::to_string(j["tokens"][p].get<int>());
    token_lines += "\n";
  }
  test::write_file_bytes(d.file("obs.jsonl"), json_lines);
  test::write_file_bytes(d.file("obs.txt"), token_lines);
  const std::string forward = "model forward --model " + m + " --world --threads 1 --tokens ";
  const auto from_lines = test::run_mapfw_split(forward + d.file("obs.txt"));
  ASSERT_EQ(from_lines.code, 0) << from_lines.err;
  ASSERT_EQ(std::count(from_lines.out.begin(), from_lines.out.end(), '\n'), 4) << from_lines.out;
  const auto from_json = test::run_mapfw_split(forward + d.file("obs.jsonl"));
  ASSERT_EQ(from_json.code, 0) << from_json.err;
  EXPECT_EQ(from_json.out, from_lines.out);
  // Standard input, straight from the other command.
  const std::string bin = test::mapfw_binary();
  const auto piped = test::stdout_of(bin + " " + tokens_of(0) + " | " + bin + " " + forward + "-");
  ASSERT_EQ(piped.code, 0) << piped.out;
  EXPECT_EQ(piped.out, from_lines.out.substr(0, from_lines.out.find('\n') + 1));
  const auto all_piped = test::stdout_of("cat " + d.file("obs.jsonl") + " | " + bin + " " + forward + "-");
  EXPECT_EQ(all_piped.out, from_lines.out);

  // A JSON line that is not a whole observation is an error naming the line and the member.
  test::write_file_bytes(d.file("short.jsonl"), json_lines.substr(0, json_lines.find('\n') + 1) + "{\"tokens\":[1,2]}\n");
  auto r = run_mapfw("model forward --model " + m + " --tokens - < " + d.file("short.jsonl"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("stdin:2: \"tokens\" holds 2 ids, expected 256"), std::string::npos) << r.out;
  std::string bad_id = json_lines.substr(0, json_lines.find('\n'));
  const size_t at = bad_id.find("\"tokens\":[") + 10;
  bad_id.replace(at, bad_id.find(',', at) - at, "67");
  test::write_file_bytes(d.file("id.jsonl"), bad_id + "\n");
  r = run_mapfw("model forward --model " + m + " --tokens " + d.file("id.jsonl"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find(d.file("id.jsonl") + ":1: \"tokens\"[0] '67' is not an id in 0..66"), std::string::npos) << r.out;
  test::write_file_bytes(d.file("cut.jsonl"), json_lines.substr(0, 40) + "\n");
  r = run_mapfw("model forward --model " + m + " --tokens " + d.file("cut.jsonl"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find(d.file("cut.jsonl") + ":1: column"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("not JSON"), std::string::npos) << r.out;
}

// A stream that never sends a newline (here: endless) ends at the line cap, an error naming
// stdin and the line; std::getline grew one string until memory ran out.
TEST(InteropCli, ForwardRefusesALineWithoutEndFromAStream) {
  test::TempDir d;
  const std::string m = d.file("m.mfw");
  ASSERT_EQ(run_mapfw("model init --config tiny --seed 5 -o " + m).code, 0);
  const std::string bin = test::mapfw_binary();
  const auto r = test::stdout_of("yes 1 | tr -d '\\n' | " + bin + " model forward --model " + m + " --tokens - 2>&1");
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("stdin:1: line longer than 1048576 bytes"), std::string::npos) << r.out;
}

TEST(InteropCli, BadTokenLinesAndBadCheckpointsAreErrorsNamingTheLineOrFile) {
  test::TempDir d;
  const std::string m = d.file("m.mapfw");
  ASSERT_EQ(run_mapfw("model init --config tiny -o " + m).code, 0);
  write_tokens(d.file("obs.txt"), 3);
  std::string lines = test::read_file_bytes(d.file("obs.txt"));
  std::string short_line = lines;
  short_line.insert(short_line.find('\n') + 1, "1 2 3\n");
  test::write_file_bytes(d.file("short.txt"), short_line);
  auto r = run_mapfw("model forward --model " + m + " --tokens " + d.file("short.txt") + " --json");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find(d.file("short.txt") + ":2: 3 tokens, expected 256"), std::string::npos) << r.out;
  std::string bad_id = lines;
  bad_id.replace(lines.rfind('\n', lines.size() - 2) + 1, 2, "67");
  test::write_file_bytes(d.file("id.txt"), bad_id);
  r = run_mapfw("model forward --model " + m + " --tokens " + d.file("id.txt") + " --json");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find(d.file("id.txt") + ":3: column 1: token 1 '67' is not an id in 0..66"), std::string::npos) << r.out;
  test::write_file_bytes(d.file("junk.pt"), "not a zip at all, just text\n");
  r = run_mapfw("model import --from mapf-gpt " + d.file("junk.pt") + " --out " + d.file("x.mfw"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find(d.file("junk.pt") + ": not a checkpoint"), std::string::npos) << r.out;
  EXPECT_FALSE(std::filesystem::exists(d.file("x.mfw")));
  r = run_mapfw("model import --from onnx " + d.file("junk.pt") + " --out " + d.file("x.mfw"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("expected mapf-gpt or mapf-world"), std::string::npos) << r.out;
}

TEST(InteropCli, FastOnlyModelsRunFastAndRefuseTheWorldModes) {
  test::TempDir d;
  const std::string m = d.file("m.mapfw");
  ASSERT_EQ(run_mapfw("model init --config tiny --seed 2 -o " + m).code, 0);
  ASSERT_EQ(run_mapfw("model export --to mapf-gpt " + m + " --out " + d.file("g.pt")).code, 0);
  ASSERT_EQ(run_mapfw("model import --from mapf-gpt " + d.file("g.pt") + " --out " + d.file("g.mfw")).code, 0);
  const std::string g = d.file("g.mfw");
  auto r = run_mapfw("eval --family random --count 1 --agents 4 --max-steps 8 --threads 1 --model " + g +
                     " --solver mapfw-fast,mapfw-fast+shield --json");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("\"mapfw-fast+shield\""), std::string::npos) << r.out;
  for (const char* solver : {"slow:2", "mapfw-think2+sample", "slow:1+shield"}) {
    r = run_mapfw("eval --family random --count 1 --agents 4 --max-steps 8 --threads 1 --model " + g + " --solver " + solver);
    EXPECT_NE(r.code, 0) << solver;
    EXPECT_NE(r.out.find("the model has no world head"), std::string::npos) << solver << "\n" << r.out;
  }
  // The render overlay shows the world head's predictions (Slow, Thinking): refused too.
  std::string grid = "type octile\nheight 8\nwidth 8\nmap\n";
  for (int row = 0; row < 8; ++row) grid += "........\n";
  const std::string map = d.write("open.map", grid);
  r = run_mapfw("render --map " + map + " --agents 4 --solver thinking:2 --max-steps 4 --model " + g + " --out " + d.file("e.svg"));
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.out.find("the model has no world head"), std::string::npos) << r.out;
  r = run_mapfw("render --map " + map + " --agents 4 --solver mapfw-fast --max-steps 4 --model " + g + " --out " + d.file("f.svg"));
  EXPECT_EQ(r.code, 0) << r.out;
  write_tokens(d.file("obs.txt"), 1);
  r = run_mapfw("model forward --model " + g + " --tokens " + d.file("obs.txt") + " --world --json --threads 1");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("no world head"), std::string::npos) << r.out;
  r = run_mapfw("model export --to mapf-world " + g + " --out " + d.file("w.pt"));
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.out.find("no world head"), std::string::npos) << r.out;
  // `mapfw submit` refuses before it connects (no coordinator is running here).
  r = run_mapfw("submit --coordinator 127.0.0.1:1 --token-file /dev/null --family random --count 1 --agents 4 --solver mapfw-slow2 --model " + g);
  EXPECT_EQ(r.code, 2) << r.out;
  EXPECT_NE(r.out.find("has no world head"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace mapfw
