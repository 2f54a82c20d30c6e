// The built-in suites: the six families of the paper's evaluation table (SPEC §7)
// made from our own generators, each with a `quick` variant, and the two
// combined suites `paper` and `quick`. They are written in the suite file format
// and read by the same parser as user files, so `docs/suites.md` can show them
// verbatim (`mapfw eval --print-suite NAME`).
#include <stdexcept>

#include "mapfw/eval/suite.hpp"

namespace mapfw::eval {

namespace {

struct FamilyText {
  const char* name;
  const char* description;
  bool needs_input;  // maps come from the user (--maps-dir / --osm): optional in the combined suites
  const char* full;  // the YAML mapping of the family (without name / optional)
  const char* quick;
};

// Sizes, agent counts, seeds and horizons of SPEC §7; quick variants keep every
// family's shape with a few maps, agent counts and seeds.
const FamilyText kFamilies[] = {
    {"random", "128 random maps 17x17..21x21, density 0.1..0.3", false,
     "    maps: {generator: random, count: 128, seed: 0}\n"
     "    agents: [8, 16, 24, 32, 48, 64, 72, 96]\n"
     "    seeds: [0]\n"
     "    horizon: 128\n",
     "    maps: {generator: random, count: 8, seed: 0}\n"
     "    agents: [8, 16, 32, 64]\n"
     "    seeds: [0]\n"
     "    horizon: 128\n"},
    {"mazes", "128 mazes 17x17..21x21 (PRIMAL2-style)", false,
     "    maps: {generator: mazes, count: 128, seed: 0}\n"
     "    agents: [8, 16, 24, 32, 48, 64, 72]\n"
     "    seeds: [0]\n"
     "    horizon: 128\n",
     "    maps: {generator: mazes, count: 8, seed: 0}\n"
     "    agents: [8, 16, 32, 64]\n"
     "    seeds: [0]\n"
     "    horizon: 128\n"},
    {"warehouse", "the 33x46 warehouse (kiva layout), 128 seeds", false,
     "    maps: {generator: warehouse}\n"
     "    agents: [32, 64, 96, 128, 160, 192]\n"
     "    seeds: {from: 0, to: 127}\n"
     "    horizon: 128\n",
     "    maps: {generator: warehouse}\n"
     "    agents: [32, 96, 192]\n"
     "    seeds: {from: 0, to: 7}\n"
     "    horizon: 128\n"},
    {"movingai", "64x64 crops of the city .map files in --maps-dir", true,
     "    maps: {folder: \"${maps_dir}\", crop: 64}\n"
     "    agents: [128, 192, 256]\n"
     "    seeds: [0]\n"
     "    horizon: 256\n",
     "    maps: {folder: \"${maps_dir}\", crop: 64, pick: 4}\n"
     "    agents: [64, 128]\n"
     "    seeds: [0]\n"
     "    horizon: 256\n"},
    {"puzzles", "16 cooperation puzzles 5x5, 10 seeds", false,
     "    maps: {generator: puzzles, count: 16, seed: 0}\n"
     "    agents: [2, 3, 4]\n"
     "    seeds: {from: 0, to: 9}\n"
     "    horizon: 128\n",
     "    maps: {generator: puzzles, count: 16, seed: 0}\n"
     "    agents: [2, 3, 4]\n"
     "    seeds: [0, 1]\n"
     "    horizon: 128\n"},
    {"europe", "60x60 maps from the OSM extract given with --osm", true,
     "    maps: {osm: \"${osm}\", size: 60, max_tiles: 137}\n"
     "    agents: [64, 96, 128]\n"
     "    seeds: [0]\n"
     "    horizon: 128\n",
     "    maps: {osm: \"${osm}\", size: 60, max_tiles: 4}\n"
     "    agents: [64, 96]\n"
     "    seeds: [0]\n"
     "    horizon: 128\n"},
};

std::string family_entry(const FamilyText& f, bool quick, bool optional) {
  std::string out = "  - name: " + std::string(f.name) + "\n";
  if (optional) out += "    optional: true\n";
  return out + (quick ? f.quick : f.full);
}

struct Builtins {
  std::vector<BuiltinSuiteInfo> infos;
  std::vector<std::string> texts;
  void add(const std::string& name, const std::string& description, const std::string& families) {
    infos.push_back({name, description});
    texts.push_back("suite: " + name + "\nsolvers: [pibt, lacam]\nfamilies:\n" + families);
  }
};

const Builtins& builtins() {
  static const Builtins all = [] {
    Builtins b;
    std::string paper, quick;
    for (const auto& f : kFamilies) {
      b.add(f.name, f.description, family_entry(f, false, false));
      b.add(std::string(f.name) + "-quick", std::string("a few maps of ") + f.name + " (CI, README)",
            family_entry(f, true, false));
      paper += family_entry(f, false, f.needs_input);
      quick += family_entry(f, true, f.needs_input);
    }
    b.add("paper", "the six families of the paper (movingai and europe when --maps-dir / --osm are given)", paper);
    b.add("quick", "the quick variants of the six families", quick);
    return b;
  }();
  return all;
}

}  // namespace

const std::vector<BuiltinSuiteInfo>& builtin_suites() { return builtins().infos; }

const std::string& builtin_suite_text(const std::string& name) {
  const Builtins& b = builtins();
  for (size_t i = 0; i < b.infos.size(); ++i)
    if (b.infos[i].name == name) return b.texts[i];
  throw std::invalid_argument("unknown built-in suite '" + name + "'");
}

}  // namespace mapfw::eval
