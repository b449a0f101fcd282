// `flocsim sweep expand|run` on sweep files: bad files fail with exit status 2, naming the key
// and the value, before any run starts; ids are stable and follow the resolved scene; a sweep
// directory holding runs of another engine version is refused. (The sweep through Snakemake
// itself is tests/workflow/sweep_test.sh.)
#include <hdf5.h>
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <string>

#include <gtest/gtest.h>

#include "cli_fixture.h"

namespace flocsim {
namespace {

namespace fs = std::filesystem;

const std::string& kBinary = test::kFlocsimBinary;

// A small scene (8 fibers to strain 0.02), so that the one test that runs it is quick.
const char* kScene = R"(name = "small"
[fiber]
segments = 5
aspect_ratio = 75
[suspension]
box = 1.5
fibers = 8
[run]
dt = 2e-4
strain = 0.02
frame_every = 0.01
checkpoint_every = 0.01
[render]
snapshots = "none"
)";

struct Result {
  int status = -1;
  std::string output;  // stdout and stderr
};

class SweepCli : public test::CliFolderTest {
 protected:
  void SetUp() override {
    CliFolderTest::SetUp();
    write("scene.toml", kScene);
  }
  // A sweep file on scene.toml with the given body.
  void write_sweep(const std::string& body) const {
    write("sweep.toml", "scene = \"scene.toml\"\n" + body);
  }
  Result run(const std::string& args) const {
    const std::string command = "cd '" + dir_.string() + "' && '" + kBinary + "' " + args + " 2>&1";
    Result r;
    FILE* p = popen(command.c_str(), "r");
    if (!p) return r;
    char buffer[4096];
    std::size_t n;
    while ((n = fread(buffer, 1, sizeof buffer, p)) > 0) r.output.append(buffer, n);
    const int status = pclose(p);
    r.status = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    return r;
  }
  // A bad sweep: `expand` and `run` both exit 2 with every fragment in the message, and `run`
  // leaves no sweep directory behind.
  void expect_refused(const std::vector<std::string>& fragments) const {
    const Result e = run("sweep expand sweep.toml");
    EXPECT_EQ(e.status, 2) << e.output;
    for (const std::string& f : fragments) EXPECT_NE(e.output.find(f), std::string::npos)
        << "missing \"" << f << "\" in: " << e.output;
    const Result r = run("sweep run sweep.toml -o out --cores 1");
    EXPECT_EQ(r.status, 2) << r.output;
    EXPECT_EQ(r.output, e.output);
    EXPECT_FALSE(fs::exists(dir_ / "out")) << "a refused sweep created its directory";
  }
  // The (point, run, seed, values) lines of `sweep expand`.
  std::vector<std::string> expand_lines() const {
    const Result r = run("sweep expand sweep.toml");
    EXPECT_EQ(r.status, 0) << r.output;
    std::vector<std::string> lines;
    std::istringstream in(r.output);
    std::string line;
    std::getline(in, line);  // summary
    std::getline(in, line);  // header
    while (std::getline(in, line)) lines.push_back(line);
    return lines;
  }

};

TEST_F(SweepCli, UnknownSceneKeyIsRefusedNamingKeyAndValue) {
  write_sweep("[vary]\ncontact.mu_sta = [0, 20]\n");
  expect_refused({"sweep.toml:3: [vary] contact.mu_sta = 0", "unknown key", "mu_stat"});
}

TEST_F(SweepCli, UnknownSweepKeyIsRefused) {
  write_sweep("[vray]\ncontact.mu_stat = [0, 20]\n");
  expect_refused({"sweep.toml:2: vray", "unknown key", "[vary]"});
  write_sweep("[search]\nkey = \"contact.mu_stat\"\nlow = 0\nhigh = 1\nwidth = 0.1\nsides = 1\n");
  expect_refused({"[search] sides = 1", "unknown key"});
}

TEST_F(SweepCli, SearchVerdictAndSideAreChecked) {
  const std::string search = "[search]\nkey = \"contact.mu_stat\"\nlow = 0\nhigh = 1\nwidth = 0.1\n";
  write_sweep(search + "side = 1\n");
  expect_refused({"[search] side = 1", "allowed: \"above\"", "or \"below\""});
  write_sweep(search + "verdict = \"intact\"\nflocculated = \"above\"\n");
  expect_refused({"flocculated = 'above' with verdict = \"intact\"", "side = \"above\""});
  write_sweep(search + "verdict = 3\n");
  expect_refused({"[search] verdict = 3", "the name of a boolean"});
  // The searched key cannot also be a grid axis.
  write_sweep("[vary]\ncontact.mu_stat = [0, 1]\n" + search);
  expect_refused({"contact.mu_stat", "set twice"});
}

TEST_F(SweepCli, SearchOnAGridExpandsTheBracketEndsOfEveryCombination) {
  write_sweep("[vary]\nfiber.stiffness = [0.01, 0.1]\n[search]\nkey = \"contact.mu_stat\"\nlow = 0\n"
              "high = 8\nwidth = 1\nverdict = \"intact\"\nside = \"above\"\n");
  const std::vector<std::string> lines = expand_lines();
  ASSERT_EQ(lines.size(), 4u);
  const char* rows[] = {"fiber.stiffness=0.01 contact.mu_stat=0", "fiber.stiffness=0.01 contact.mu_stat=8",
                        "fiber.stiffness=0.1 contact.mu_stat=0", "fiber.stiffness=0.1 contact.mu_stat=8"};
  for (std::size_t k = 0; k < 4; ++k)
    EXPECT_NE(lines[k].find(rows[k]), std::string::npos) << rows[k] << " is not line " << k << ": " << lines[k];
}

TEST_F(SweepCli, EmptyRangeOrListIsRefused) {
  write_sweep("[vary]\nfiber.stiffness = { from = 0.01, to = 0.05, count = 0 }\n");
  expect_refused({"sweep.toml:3: fiber.stiffness", "count = 0", "empty range"});
  write_sweep("[vary]\nrun.seed = { from = 3, to = 1 }\n");
  expect_refused({"run.seed", "from = 3", "empty range (from > to)"});
  write_sweep("[vary]\ncontact.mu_stat = []\n");
  expect_refused({"contact.mu_stat = []", "empty list"});
}

TEST_F(SweepCli, ValueTheSceneRejectsIsRefusedNamingKeyAndValue) {
  // The second value is the bad one: the first point resolves, the second stops the sweep.
  write_sweep("[vary]\ncontact.mu_stat = [0, -1]\n");
  expect_refused({"sweep.toml:3: [vary] contact.mu_stat = -1", "out of range",
                  "at the point contact.mu_stat = -1"});
  write_sweep("[set]\nrun.dt = 0\n");
  expect_refused({"sweep.toml:3: [set] run.dt = 0", "out of range"});
  // A wrong type, as `flocsim run --set` would refuse it.
  write_sweep("[[zip]]\nfiber.joint = [\"ball\", \"hinge\"]\nfiber.segments = [5, 4]\n");
  expect_refused({"[zip] fiber.joint = \"hinge\"", "fiber.segments = 4"});
}

TEST_F(SweepCli, ZippedKeysNeedEqualLengths) {
  write_sweep("[[zip]]\nsuspension.fibers = [8, 10]\nsuspension.box = [1.5, 2.0, 2.5]\n");
  expect_refused({"suspension.box has 3 values and suspension.fibers has 2"});
}

TEST_F(SweepCli, EverySweepOfTheProjectExpands) {
  // The studies' sweep files (sweeps/) stay valid as scene keys change: each expands, and the
  // count of runs it prints is what its keys make (points x seeds, or a search's bracket ends).
  const std::map<std::string, std::string> runs = {
      {"example", "4 points, 8 runs"},          {"fig5_star", "12 points, 12 runs"},
      {"mu_range", "7 points, 21 runs"},        {"mu_min", "2 points, 4 runs"},
      {"fig8_kinetic", "7 points, 14 runs"},    {"fig8_mu_min", "2 points, 4 runs"},
      {"fig9_gr", "4 points, 8 runs"},          {"fig9_attraction", "4 points, 8 runs"},
      {"fig13_joints", "6 points, 12 runs"},    {"fig13_box3", "3 points, 3 runs"},
      {"star_stiff", "8 points, 8 runs"},       {"floc_strength", "4 points, 4 runs"},
      {"flow_cessation", "6 points, 6 runs"},   {"fig10_12_short", "18 points, 36 runs"},
      {"fig6_stiffness", "10 points, 20 runs"}, {"fig7_curvature", "18 points, 36 runs"},
      {"fig7_segments", "6 points, 12 runs"}};
  std::set<std::string> found;
  for (const auto& entry : fs::directory_iterator(fs::path(FLOCSIM_SOURCE_DIR) / "sweeps")) {
    if (entry.path().extension() != ".toml") continue;
    const std::string name = entry.path().stem().string();
    found.insert(name);
    const Result r = run("sweep expand '" + entry.path().string() + "'");
    EXPECT_EQ(r.status, 0) << name << ": " << r.output;
    ASSERT_TRUE(runs.count(name)) << name << " is not listed here";
    EXPECT_NE(r.output.find(runs.at(name)), std::string::npos) << name << ": " << r.output;
  }
  EXPECT_EQ(found.size(), runs.size());
}

TEST_F(SweepCli, ExpansionCrossesZipsAndPoolsSeeds) {
  write_sweep(
      "[vary]\ncontact.mu_stat = { from = 0, to = 0.3, count = 4 }\nrun.seed = { from = 1, to = 3 }\n"
      "[[zip]]\nsuspension.fibers = [8, 10]\nsuspension.box = [1.5, 1.6]\n");
  const auto lines = expand_lines();
  ASSERT_EQ(lines.size(), 4u * 2u * 3u);  // 4 mu_stat x 2 zipped pairs, 3 seeds each
  std::set<std::string> points, runs;
  std::map<std::string, std::set<std::string>> seeds_of_point;
  const std::regex row(R"(([0-9a-f]{16})\s+([0-9a-f]{16})\s+(\d+)\s+(.*))");
  for (const std::string& l : lines) {
    std::smatch m;
    ASSERT_TRUE(std::regex_match(l, m, row)) << l;
    points.insert(m[1]);
    runs.insert(m[2]);
    seeds_of_point[m[1]].insert(m[3]);
  }
  EXPECT_EQ(points.size(), 8u);
  EXPECT_EQ(runs.size(), 24u);
  for (const auto& [p, seeds] : seeds_of_point) EXPECT_EQ(seeds, (std::set<std::string>{"1", "2", "3"})) << p;
  // The range's values are exact at both ends and the zip pairs stay paired.
  EXPECT_NE(lines[0].find("contact.mu_stat=0 suspension.fibers=8 suspension.box=1.5"), std::string::npos)
      << lines[0];
  EXPECT_NE(lines[3].find("contact.mu_stat=0 suspension.fibers=10 suspension.box=1.6"), std::string::npos)
      << lines[3];
  EXPECT_NE(lines.back().find("contact.mu_stat=0.3 suspension.fibers=10"), std::string::npos)
      << lines.back();
}

TEST_F(SweepCli, IdsAreStableAndFollowTheResolvedScene) {
  write_sweep("[vary]\ncontact.mu_stat = [0, 20]\n");
  const auto first = expand_lines();
  EXPECT_EQ(expand_lines(), first);
  // Written another way, the same scene: the same ids.
  write_sweep("[vary]\n\"contact.mu_stat\" = [0.0, 20.0]\n[set]\nrun.dt = 0.0002\n");
  EXPECT_EQ(expand_lines(), first);
  // One key changed for every point: every id changes.
  write_sweep("[vary]\ncontact.mu_stat = [0, 20]\n[set]\ncontact.mu_kin = 0.5\n");
  const auto changed = expand_lines();
  ASSERT_EQ(changed.size(), first.size());
  for (std::size_t i = 0; i < first.size(); ++i)
    EXPECT_NE(changed[i].substr(0, 34), first[i].substr(0, 34)) << changed[i];
}

TEST_F(SweepCli, RunsOfAnotherEngineVersionAreRefused) {
  write_sweep("[vary]\ncontact.mu_stat = [0, 20]\n");
  const auto lines = expand_lines();
  ASSERT_FALSE(lines.empty());
  const std::string run_id = lines[0].substr(18, 16);
  // A trajectory in that run's place, stamped as made by another flocsim.
  ASSERT_EQ(run("run scene.toml -o other.h5 --quiet").status, 0);
  const hid_t f = H5Fopen(path("other.h5").c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  const hid_t creator = H5Gopen2(f, "/h5md/creator", H5P_DEFAULT);
  H5Adelete(creator, "version");
  const hid_t type = H5Tcopy(H5T_C_S1);
  H5Tset_size(type, H5T_VARIABLE);
  H5Tset_cset(type, H5T_CSET_UTF8);
  const hid_t space = H5Screate(H5S_SCALAR);
  const hid_t a = H5Acreate2(creator, "version", type, space, H5P_DEFAULT, H5P_DEFAULT);
  const char* old_version = "0.0.1+gfeedfacecafe";
  ASSERT_GE(H5Awrite(a, type, &old_version), 0);
  H5Aclose(a);
  H5Sclose(space);
  H5Tclose(type);
  H5Gclose(creator);
  H5Fclose(f);
  fs::create_directories(dir_ / "out/runs" / run_id);
  fs::copy_file(path("other.h5"), dir_ / "out/runs" / run_id / "run.h5");

  const Result r = run("sweep run sweep.toml -o out --cores 1");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("flocsim 0.0.1+gfeedfacecafe"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("--allow-mixed-versions"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir_ / "out/.snakemake")) << "snakemake was started";
}

}  // namespace
}  // namespace flocsim
