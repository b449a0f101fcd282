// The floc-watching commands end to end on a small scene: tracked floc events in `analyze
// --json` and in /analysis, `render --whole-flocs` and `--view panel`, and `report` for two
// realisations (the page itself is tested in a browser by tests/report/report_browser_test.py).
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "cli_fixture.h"
#include "io/h5md.h"

namespace flocsim {
namespace {

namespace fs = std::filesystem;

const char* kSmallScene = R"(name = "small"
[fiber]
segments = 5
aspect_ratio = 75
[suspension]
box = 1.5
fibers = 8
[contact]
mu_stat = 20
[run]
dt = 2e-4
strain = 0.4
frame_every = 0.02
checkpoint_every = 0.2
[analysis]
from_strain = 0.2
[render]
snapshots = "none"
)";

class FlocViewsCli : public test::CliFolderTest {
 protected:
  void SetUp() override {
    CliFolderTest::SetUp();
    write("small.toml", kSmallScene);
  }
  // Runs flocsim in the test folder; stdout goes to `out`.
  int flocsim(const std::string& args, std::string* out = nullptr) const {
    const std::string command = "cd '" + dir_.string() + "' && '" + test::kFlocsimBinary + "' " +
                                args + " > out.txt 2> err.txt";
    const int status = std::system(command.c_str());
    if (out) {
      std::stringstream text;
      text << std::ifstream(path("out.txt")).rdbuf();
      *out = text.str();
    }
    return WEXITSTATUS(status);
  }
  // Width and height from a PNG's IHDR chunk.
  std::pair<int, int> png_size(const std::string& name) const {
    std::ifstream in(path(name), std::ios::binary);
    unsigned char header[24] = {};
    in.read(reinterpret_cast<char*>(header), 24);
    auto be = [&](int at) { return (header[at] << 24) | (header[at + 1] << 16) | (header[at + 2] << 8) | header[at + 3]; };
    return {be(16), be(20)};
  }
};

TEST_F(FlocViewsCli, TrackedEventsInJsonAndInTheFile) {
  ASSERT_EQ(flocsim("run small.toml -o a.h5 -q"), 0);
  const auto stored = TrajectoryReader::open(path("a.h5")).read_analysis();
  ASSERT_TRUE(stored.has_value());
  EXPECT_GT(std::get<double>(stored->attributes.at(kRunWallSeconds)), 0.0);
  ASSERT_TRUE(stored->attributes.count("floc_events_count"));
  const auto events = std::get<std::int64_t>(stored->attributes.at("floc_events_count"));
  std::string json;
  ASSERT_EQ(flocsim("analyze a.h5 --json", &json), 0);
  EXPECT_NE(json.find("\"floc_tracking\": {\"events\": ["), std::string::npos) << json;
  EXPECT_NE(json.find("\"lifetimes\": ["), std::string::npos) << json;
  // As many events in the JSON as run recorded; analyze keeps the wall time.
  std::size_t kinds = 0;
  for (std::size_t at = 0; (at = json.find("\"kind\": ", at)) != std::string::npos; ++at) ++kinds;
  EXPECT_EQ(kinds, static_cast<std::size_t>(events));
  const auto again = TrajectoryReader::open(path("a.h5")).read_analysis();
  EXPECT_TRUE(again->attributes.count(kRunWallSeconds));
  EXPECT_EQ(std::get<std::int64_t>(again->attributes.at("floc_events_count")), events);
}

TEST_F(FlocViewsCli, WholeFlocsPanelAndReport) {
  ASSERT_EQ(flocsim("run small.toml -o s1.h5 -q"), 0);
  ASSERT_EQ(flocsim("run small.toml -o s2.h5 -q --set run.seed=2"), 0);
  std::string out;
  const int rendered = flocsim("render s1.h5 --whole-flocs --view panel --color floc --size 96x96 "
                               "--out png", &out);
  if (rendered == 2 && out.empty()) GTEST_SKIP() << "this build has no renderer";
  ASSERT_EQ(rendered, 0) << out;
  const auto [w, h] = png_size("png/frame_00020.png");
  EXPECT_GT(w, 3 * 96);  // three views side by side
  EXPECT_GT(h, 96);      // with a label band below
  ASSERT_EQ(flocsim("report s1.h5 s2.h5 -o rep --size 96x96 --max-frames 5"), 0);
  std::stringstream page;
  page << std::ifstream(path("rep/index.html")).rdbuf();
  EXPECT_NE(page.str().find("pooled (2 realisations)"), std::string::npos);
  EXPECT_EQ(page.str().find("http://"), page.str().find("http://www.w3.org/2000/svg"));
  EXPECT_TRUE(fs::exists(path("rep/run1/frame_00020.png")));  // the last frame is always drawn
  EXPECT_TRUE(fs::exists(path("rep/run2/frame_00020.png")));
  EXPECT_EQ(flocsim("report missing.h5 -o rep2"), 2);
}

}  // namespace
}  // namespace flocsim
