// Shards (`navmc run --shard K/N`), `navmc merge` and build identity (issue 15 items 2 and 4):
// the shard assignment covers every run exactly once; shards 1/3..3/3 merged equal the
// single-process file bitwise (store full and summary); a merge with a missing, duplicated,
// foreign or other-build shard is refused with a message naming it; a shard interrupted and
// resumed equals the uninterrupted shard; --resume refuses another shard or another build
// unless --allow-mixed-builds, which the file then records.
#include "navmc/config/toml_table.hpp"
#include "navmc/montecarlo/build_identity.hpp"
#include "navmc/montecarlo/campaign.hpp"
#include "navmc/montecarlo/campaign_runner.hpp"
#include "navmc/montecarlo/h5.hpp"
#include "navmc/montecarlo/merge.hpp"
#include "navmc/montecarlo/results_file.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "scratch_dir.hpp"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace navmc::mc {
namespace {

namespace fs = std::filesystem;
const std::string kCi = std::string(NAVMC_SOURCE_DIR) + "/montecarlo/campaigns/ci-tiny.toml";

struct TempDir : test::TestDir {
  TempDir() : TestDir("navmc_shard") {}
};

std::string text_of(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// ci-tiny (4 cells) with 6 runs per cell: 24 runs in 6 blocks of 4, two per shard of 3, so
// every shard holds parts of several cells and one cell is split between shards.
std::string replaced(const std::string& text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  if (at == std::string::npos) return text;
  return text.substr(0, at) + to + text.substr(at + from.size());
}

Campaign campaign(const std::string& replace_from = "", const std::string& replace_to = "") {
  std::string text = replaced(text_of(kCi), "runs = 4", "runs = 6");
  if (!replace_from.empty()) text = replaced(text, replace_from, replace_to);
  return parse_campaign_string(text, kCi, fs::path(kCi).parent_path().string());
}

CampaignOutcome run(const Campaign& c, const std::string& out, const std::string& shard = "", int threads = 1,
                    long long stop_after = -1, bool resume = false, bool allow_mixed = false) {
  RunOptions o;
  o.output_path = out;
  o.threads = threads;
  o.stop_after_runs = stop_after;
  o.resume = resume;
  o.allow_mixed_builds = allow_mixed;
  if (!shard.empty()) o.selection = RunSelection::parse(shard);
  return run_campaign(c, o);
}

MergeOutcome merge(const std::string& out, const std::vector<std::string>& in, bool allow_mixed = false) {
  MergeOptions o;
  o.output_path = out;
  o.inputs = in;
  o.allow_mixed_builds = allow_mixed;
  return merge_campaign_files(o);
}

void expect_same_content(const std::string& a, const std::string& b) {
  const auto da = digest_results_file(a);
  const auto db = digest_results_file(b);
  ASSERT_EQ(da.size(), db.size());
  for (std::size_t i = 0; i < da.size(); ++i) {
    ASSERT_EQ(da[i].first, db[i].first);
    EXPECT_EQ(da[i].second, db[i].second) << "differs: " << da[i].first;
  }
}

std::string config_error(const std::function<void()>& f) {
  try {
    f();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no ConfigError)";
}

void set_root_string(const std::string& path, const char* name, const std::string& value) {
  const h5::Id f = h5::open_file(path, true);
  h5::write_attr(f, name, value);
}

TEST(RunSelection, EveryRunInExactlyOneShardAndOrdinalsCount) {
  for (std::uint32_t n : {1u, 2u, 3u, 7u}) {
    for (std::uint32_t runs : {1u, 5u, 6u, 100u}) {
      std::vector<int> hits(4 * runs, 0);
      for (std::uint32_t k = 1; k <= n; ++k) {
        const RunSelection s = RunSelection::parse(fmt::format("{}/{}", k, n));
        for (std::uint64_t c = 0; c < 4; ++c) {
          std::uint32_t ordinal = 0;
          for (std::uint32_t r = 0; r < runs; ++r)
            if (s.owns(c, r, runs)) {
              ++hits[c * runs + r];
              EXPECT_EQ(s.ordinal(c, r, runs), ordinal++);
            }
          EXPECT_EQ(s.owned_in_cell(c, runs), ordinal);
        }
      }
      for (int h : hits) EXPECT_EQ(h, 1);
    }
  }
  EXPECT_NE(config_error([] { RunSelection::parse("0/3"); }).find("K/N"), std::string::npos);
  EXPECT_NE(config_error([] { RunSelection::parse("4/3"); }).find("4/3"), std::string::npos);
  EXPECT_NE(config_error([] { RunSelection::parse("2-3"); }).find("K/N"), std::string::npos);
}

TEST(Shards, ThreeShardsMergedEqualTheSingleProcessFile) {
  for (const char* store : {"full", "summary"}) {
    SCOPED_TRACE(store);
    TempDir tmp;
    const Campaign c = campaign("store = \"full\"", std::string("store = \"") + store + "\"");
    ASSERT_TRUE(run(c, tmp.file("single.h5"), "", 2).complete);
    std::uint64_t owned = 0;
    for (int k = 1; k <= 3; ++k) {
      const CampaignOutcome o = run(c, tmp.file(fmt::format("s{}.h5", k)), fmt::format("{}/3", k));
      EXPECT_TRUE(o.complete);
      EXPECT_EQ(o.runs_total, 8u);  // two blocks of 4
      owned += o.runs_done_now;
    }
    EXPECT_EQ(owned, 24u);
    const MergeOutcome m = merge(tmp.file("merged.h5"), {tmp.file("s3.h5"), tmp.file("s1.h5"), tmp.file("s2.h5")});
    EXPECT_EQ(m.runs, 24u);
    EXPECT_TRUE(m.mixed_builds.empty());
    expect_same_content(tmp.file("single.h5"), tmp.file("merged.h5"));
  }
}

TEST(Shards, MergeRefusesMissingDuplicatedAndForeignShards) {
  TempDir tmp;
  const Campaign c = campaign();
  for (int k = 1; k <= 3; ++k) run(c, tmp.file(fmt::format("s{}.h5", k)), fmt::format("{}/3", k));
  const std::string missing = config_error([&] { merge(tmp.file("m1.h5"), {tmp.file("s1.h5"), tmp.file("s3.h5")}); });
  EXPECT_NE(missing.find("runs in no input"), std::string::npos) << missing;
  // Shard 2/3 owns global blocks 1 and 4 (runs 4-7, 16-19): cell 0 runs 4-5, cell 1 runs 0-1,
  // cell 2 runs 4-5, cell 3 runs 0-1.
  EXPECT_NE(missing.find("cell 0: runs 4-5"), std::string::npos) << missing;
  EXPECT_NE(missing.find("cell 3: runs 0-1"), std::string::npos) << missing;
  EXPECT_EQ(missing.find("cell 0: runs 0"), std::string::npos) << missing;
  EXPECT_FALSE(fs::exists(tmp.file("m1.h5")));

  fs::copy_file(tmp.file("s1.h5"), tmp.file("s1-copy.h5"));
  const std::string twice = config_error(
      [&] { merge(tmp.file("m2.h5"), {tmp.file("s1.h5"), tmp.file("s2.h5"), tmp.file("s3.h5"), tmp.file("s1-copy.h5")}); });
  EXPECT_NE(twice.find("more than one input"), std::string::npos) << twice;
  EXPECT_NE(twice.find("s1-copy.h5"), std::string::npos) << twice;

  const Campaign other = campaign("seed = 7", "seed = 8");
  run(other, tmp.file("other2.h5"), "2/3");
  const std::string foreign =
      config_error([&] { merge(tmp.file("m3.h5"), {tmp.file("s1.h5"), tmp.file("other2.h5"), tmp.file("s3.h5")}); });
  EXPECT_NE(foreign.find("not shards of one campaign"), std::string::npos) << foreign;
  EXPECT_NE(foreign.find("campaign_seed"), std::string::npos) << foreign;
  EXPECT_FALSE(fs::exists(tmp.file("m3.h5")));
}

TEST(Shards, MergeOfDifferentBuildsNeedsTheFlagAndIsRecorded) {
  TempDir tmp;
  const Campaign c = campaign();
  ASSERT_TRUE(run(c, tmp.file("single.h5")).complete);
  for (int k = 1; k <= 3; ++k) run(c, tmp.file(fmt::format("s{}.h5", k)), fmt::format("{}/3", k));
  set_root_string(tmp.file("s2.h5"), "build_flags", "Release -O2 -ffast-math");
  const std::vector<std::string> in = {tmp.file("s1.h5"), tmp.file("s2.h5"), tmp.file("s3.h5")};
  const std::string refused = config_error([&] { merge(tmp.file("m.h5"), in); });
  EXPECT_NE(refused.find("different navmc builds"), std::string::npos) << refused;
  EXPECT_NE(refused.find("-ffast-math"), std::string::npos) << refused;
  const MergeOutcome m = merge(tmp.file("m.h5"), in, /*allow_mixed=*/true);
  ASSERT_EQ(m.mixed_builds.size(), 2u);
  const h5::Id f = h5::open_file_for_reading(tmp.file("m.h5"));
  EXPECT_EQ(h5::read_attr_strings(f, "mixed_builds").size(), 2u);
  // The data are still the single-process data: only the build record differs.
  const auto single = digest_results_file(tmp.file("single.h5"));
  const auto merged = digest_results_file(tmp.file("m.h5"));
  ASSERT_EQ(single.size(), merged.size());
  for (std::size_t i = 0; i < single.size(); ++i) {
    ASSERT_EQ(single[i].first, merged[i].first);
    if (single[i].first != "/@mixed_builds") {
      EXPECT_EQ(single[i].second, merged[i].second) << single[i].first;
    }
  }
}

TEST(Shards, InterruptedShardResumesToTheUninterruptedShard) {
  TempDir tmp;
  const Campaign c = campaign();
  ASSERT_TRUE(run(c, tmp.file("whole.h5"), "2/3").complete);
  const CampaignOutcome part = run(c, tmp.file("part.h5"), "2/3", 1, /*stop_after=*/3);
  EXPECT_FALSE(part.complete);
  EXPECT_EQ(part.runs_done_now, 3u);
  const std::string wrong = config_error([&] { run(c, tmp.file("part.h5"), "1/3", 1, -1, true); });
  EXPECT_NE(wrong.find("shard 2/3"), std::string::npos) << wrong;
  const std::string unsharded = config_error([&] { run(c, tmp.file("part.h5"), "", 1, -1, true); });
  EXPECT_NE(unsharded.find("every run"), std::string::npos) << unsharded;
  const CampaignOutcome rest = run(c, tmp.file("part.h5"), "2/3", 2, -1, true);
  EXPECT_TRUE(rest.complete);
  EXPECT_EQ(rest.runs_done_before, 3u);
  EXPECT_EQ(rest.runs_done_now, 5u);
  expect_same_content(tmp.file("whole.h5"), tmp.file("part.h5"));
}

TEST(BuildIdentity, RecordedInEveryFileAndResumeOfAnotherBuildNeedsTheFlag) {
  TempDir tmp;
  const Campaign c = campaign();
  run(c, tmp.file("a.h5"), "", 1, /*stop_after=*/5);
  {
    const h5::Id f = h5::open_file_for_reading(tmp.file("a.h5"));
    EXPECT_EQ(read_build_identity(f), this_build());
    EXPECT_FALSE(this_build().compiler.empty());
    EXPECT_FALSE(this_build().isa.empty());
    EXPECT_FALSE(this_build().flags.empty());
    EXPECT_TRUE(read_mixed_builds(f).empty());
  }
  set_root_string(tmp.file("a.h5"), "build_isa", "x86-64 sse4.2 avx avx2 fma avx512f (another machine)");
  const std::string refused = config_error([&] { run(c, tmp.file("a.h5"), "", 1, -1, true); });
  EXPECT_NE(refused.find("another navmc build"), std::string::npos) << refused;
  EXPECT_NE(refused.find("another machine"), std::string::npos) << refused;
  EXPECT_TRUE(run(c, tmp.file("a.h5"), "", 1, -1, true, /*allow_mixed=*/true).complete);
  const h5::Id f = h5::open_file_for_reading(tmp.file("a.h5"));
  const std::vector<std::string> mixed = read_mixed_builds(f);
  ASSERT_EQ(mixed.size(), 2u);
  EXPECT_NE(mixed[0].find("another machine"), std::string::npos);
  EXPECT_EQ(mixed[1], this_build().summary());
}

}  // namespace
}  // namespace navmc::mc
