// `--resume` must not mix models (issue 14, item 3): the results file stores the SHA-256 of every
// file the campaign reads (root input_files / input_digests), and a resume whose inputs differ is
// refused naming the file, leaving the file untouched; with unchanged inputs the resumed file
// equals the uninterrupted one.
#include "navmc/config/toml_table.hpp"
#include "navmc/imu/imu_grade.hpp"
#include "navmc/montecarlo/campaign.hpp"
#include "navmc/montecarlo/campaign_runner.hpp"
#include "navmc/montecarlo/h5.hpp"
#include "navmc/montecarlo/input_files.hpp"
#include "navmc/montecarlo/results_file.hpp"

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

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void write_text(const std::string& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

struct Dir : test::TestDir {
  Dir() : TestDir("navmc_input_digest") {}
};

CampaignOutcome run(const Campaign& c, const std::string& out, long long stop_after, bool resume) {
  RunOptions o;
  o.output_path = out;
  o.threads = 2;
  o.stop_after_runs = stop_after;
  o.resume = resume;
  return run_campaign(c, o);
}

TEST(InputDigest, Sha256MatchesTheFips180Examples) {
  EXPECT_EQ(sha256_hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  // Two blocks (the padding crosses the 56-byte boundary).
  EXPECT_EQ(sha256_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  EXPECT_EQ(sha256_hex(std::string(1000000, 'a')),
            "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

// The ci-tiny campaign with its scenario in a file that takes the IMU from a grade file.
struct GradeFileCampaign {
  explicit GradeFileCampaign(const Dir& d) : campaign(d.file("c.toml")), scenario(d.file("s.toml")), grade(d.file("g.toml")) {
    std::string text = read_text(std::string(NAVMC_SOURCE_DIR) + "/montecarlo/campaigns/ci-tiny.toml");
    const std::size_t sc = text.find("[scenario]"), grid = text.find("[grid]");
    std::string scen = text.substr(sc, grid - sc);
    // Strip the "scenario." prefix of the inline tables: the same scenario as a file.
    for (std::size_t p; (p = scen.find("[scenario.")) != std::string::npos;) scen.erase(p + 1, 9);
    scen.erase(0, std::string("[scenario]\n").size());
    scen.replace(scen.find("grade = \"tactical\""), 18, "grade_file = \"g.toml\"");
    write_text(scenario, scen);
    write_text(campaign, text.substr(0, sc) + "scenario_file = \"s.toml\"\n\n" + text.substr(grid));
    write_text(grade, imu_grade_text("tactical"));
  }
  std::string campaign, scenario, grade;
};

TEST(InputDigest, ResumeRefusesAChangedGradeFileNamingItAndResumesIdenticallyWhenUnchanged) {
  Dir d;
  const GradeFileCampaign files(d);
  const Campaign c = parse_campaign_file(files.campaign);
  ASSERT_EQ(c.input_files.size(), 2u);
  EXPECT_EQ(c.input_files[0].path, files.scenario);
  EXPECT_EQ(c.input_files[1].path, files.grade);
  EXPECT_EQ(c.input_files[1].sha256, sha256_of_file(files.grade));

  const std::string ref = d.file("ref.h5"), part = d.file("part.h5");
  ASSERT_TRUE(run(c, ref, -1, false).complete);
  {
    const h5::Id f = h5::open_file_for_reading(ref);
    EXPECT_EQ(h5::read_attr_strings(f, "input_files"), (std::vector<std::string>{files.scenario, files.grade}));
    EXPECT_EQ(h5::read_attr_strings(f, "input_digests"),
              (std::vector<std::string>{sha256_of_file(files.scenario), sha256_of_file(files.grade)}));
  }
  ASSERT_TRUE(run(c, part, 6, false).interrupted);
  const std::string part_before = sha256_of_file(part);

  // Another model: one more leading digit on the first accelerometer value (the campaign and
  // scenario texts stay the same).
  const std::string original = read_text(files.grade);
  std::string changed = original;
  const std::size_t accel = changed.find("[accel]");
  ASSERT_NE(accel, std::string::npos) << original;
  changed.insert(changed.find("= ", accel) + 2, "9");
  write_text(files.grade, changed);
  const Campaign c2 = parse_campaign_file(files.campaign);
  try {
    run(c2, part, -1, true);
    ADD_FAILURE() << "resumed with a changed grade file";
  } catch (const ConfigError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(files.grade), std::string::npos) << msg;
    EXPECT_NE(msg.find("changed"), std::string::npos) << msg;
    EXPECT_NE(msg.find(part), std::string::npos) << msg;
  }
  EXPECT_EQ(sha256_of_file(part), part_before) << "a refused resume changed the file";

  // Restored: the resume completes the file to exactly the uninterrupted result.
  write_text(files.grade, original);
  const Campaign c3 = parse_campaign_file(files.campaign);
  const CampaignOutcome rest = run(c3, part, -1, true);
  EXPECT_TRUE(rest.complete);
  EXPECT_EQ(rest.runs_done_before, 6u);
  EXPECT_EQ(digest_results_file(ref), digest_results_file(part));
}

TEST(InputDigest, ResumeRefusesAFileWhoseStoredDigestDiffersFromTheInputNow) {
  // The stored digest list edited to stand for another grade file: the comparison is against
  // what the file says, not against a cache of this process.
  Dir d;
  const GradeFileCampaign files(d);
  const Campaign c = parse_campaign_file(files.campaign);
  const std::string part = d.file("part.h5");
  ASSERT_TRUE(run(c, part, 3, false).interrupted);
  {
    const h5::Id f = h5::open_file(part, true);
    h5::write_attr(f, "input_digests", std::vector<std::string>{c.input_files[0].sha256, std::string(64, '0')});
  }
  try {
    run(c, part, -1, true);
    ADD_FAILURE() << "resumed a file whose stored grade digest differs";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(files.grade), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace navmc::mc
