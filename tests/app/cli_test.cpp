// The flocsim command line end to end: exit statuses, messages, reproducibility, interruption,
// kill -9 and resume. Each test runs the real binary on a small scene.
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "cli_fixture.h"
#include "io/h5md.h"
#include "io/scene.h"

namespace flocsim {
namespace {

namespace fs = std::filesystem;

const std::string& kBinary = test::kFlocsimBinary;

// A small, fast scene: 8 fibers of the paper's kind, sheared to strain 0.4.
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
checkpoint_every = 0.02
[analysis]
from_strain = 0.2
[render]
snapshots = "none"
)";

struct Result {
  int status = -1;  // exit status, or 128 + signal
  std::string out, err;
};

class Cli : public test::CliFolderTest {
 protected:
  void SetUp() override {
    CliFolderTest::SetUp();
    write("small.toml", kSmallScene);
  }

  // Runs flocsim with `args`; if `kill_after_line` is set, sends `sig` once stderr has printed a
  // line containing it.
  Result run(const std::vector<std::string>& args, const std::string& kill_after_line = "",
             int sig = SIGKILL) const {
    int out_pipe[2], err_pipe[2];
    EXPECT_EQ(pipe(out_pipe), 0);
    EXPECT_EQ(pipe(err_pipe), 0);
    const pid_t pid = fork();
    if (pid == 0) {
      dup2(out_pipe[1], 1);
      dup2(err_pipe[1], 2);
      close(out_pipe[0]);
      close(err_pipe[0]);
      if (chdir(dir_.c_str()) != 0) _exit(127);
      std::vector<char*> argv{const_cast<char*>(kBinary.c_str())};
      for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
      argv.push_back(nullptr);
      execv(kBinary.c_str(), argv.data());
      _exit(127);
    }
    close(out_pipe[1]);
    close(err_pipe[1]);
    Result r;
    char buf[4096];
    bool killed = false;
    ssize_t n;
    while ((n = read(err_pipe[0], buf, sizeof buf)) > 0) {
      r.err.append(buf, static_cast<std::size_t>(n));
      if (!killed && !kill_after_line.empty() && r.err.find(kill_after_line) != std::string::npos) {
        kill(pid, sig);
        killed = true;
      }
    }
    while ((n = read(out_pipe[0], buf, sizeof buf)) > 0) r.out.append(buf, static_cast<std::size_t>(n));
    close(out_pipe[0]);
    close(err_pipe[0]);
    int status = 0;
    waitpid(pid, &status, 0);
    r.status = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    return r;
  }

};

// Positions and orientations of the last frame, bit for bit.
std::vector<double> last_frame_bits(const std::string& file) {
  const TrajectoryReader reader = TrajectoryReader::open(file);
  const Frame f = reader.read_frame(reader.frames() - 1);
  std::vector<double> v;
  for (const auto& r : f.r) v.insert(v.end(), {r.x(), r.y(), r.z()});
  for (const auto& q : f.q) v.insert(v.end(), {q.w(), q.x(), q.y(), q.z()});
  v.push_back(f.strain);
  return v;
}

// --version and every trajectory name the commit of the tree the binary was built from, and say
// "-dirty" where its tracked files differed from that commit: taken when the binary is built
// (cmake/write_flocsim_version.cmake), so an edit after configuring is not recorded as clean.
TEST_F(Cli, VersionNamesTheCommitAndWhetherTheTreeDiffersFromIt) {
  const std::string source = FLOCSIM_SOURCE_DIR;
  const auto shell = [](const std::string& command) {
    std::string out;
    FILE* pipe = popen(command.c_str(), "r");
    if (!pipe) return std::pair<int, std::string>{-1, out};
    char buffer[256];
    while (fgets(buffer, sizeof buffer, pipe)) out += buffer;
    const int status = pclose(pipe);
    while (!out.empty() && (out.back() == '\n' || out.back() == '\r')) out.pop_back();
    return std::pair<int, std::string>{WEXITSTATUS(status), out};
  };
  const auto [git_status, commit] = shell("git -C '" + source + "' rev-parse --short=12 HEAD 2>/dev/null");
  if (git_status != 0) GTEST_SKIP() << "the source tree is not a git checkout";
  const bool dirty = shell("git -C '" + source + "' diff --quiet HEAD -- 2>/dev/null").first != 0;
  const Result version = run({"--version"});
  ASSERT_EQ(version.status, 0) << version.err;
  EXPECT_NE(version.out.find("+g" + commit + (dirty ? "-dirty" : "")), std::string::npos)
      << version.out << " (HEAD " << commit << (dirty ? ", tree differs" : "")
      << "; a binary older than the tree needs a build)";
  if (!dirty) {
    EXPECT_EQ(version.out.find("-dirty"), std::string::npos) << version.out;
  }
}

TEST_F(Cli, RunWritesTrajectoryAndSummary) {
  const Result r = run({"run", "small.toml", "-o", "a.h5", "--quiet"});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("g(0.01L)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("<n_c>"), std::string::npos) << r.out;
  const TrajectoryReader reader = TrajectoryReader::open(path("a.h5"));
  EXPECT_EQ(reader.frames(), 21);  // strain 0 and every 0.02 up to 0.4
  EXPECT_TRUE(reader.read_analysis().has_value());
}

TEST_F(Cli, LiteralEq7AtMuKinFarAboveMuStatStopsNamingTheOtherLaw) {
  // The quick scene (30 Fig. 3(a) fibers) at (mu_stat, mu_kin) = (20, 200): with the default
  // contact.kinetic_law = "eq7" the reversed slips open a joint within strain ~1 (the run stops
  // with exit 3, keeps its checkpoint and says which law holds such contacts); with
  // "no_reversal" the same run goes through.
  const std::string quick = std::string(FLOCSIM_SOURCE_DIR) + "/scenes/quick.toml";
  const std::vector<std::string> common{"run", quick, "--set", "contact.mu_kin=200", "--set",
                                        "run.strain=1.5", "--set", "analysis.from_strain=0.5",
                                        "--set", "render.snapshots=none",
                                        "--quiet"};
  auto args = common;
  args.insert(args.end(), {"-o", "eq7.h5"});
  const Result literal = run(args);
  EXPECT_EQ(literal.status, 3) << literal.err;
  EXPECT_NE(literal.err.find("instability"), std::string::npos) << literal.err;
  EXPECT_NE(literal.err.find("contact.kinetic_law = \"no_reversal\""), std::string::npos)
      << literal.err;
  args = common;
  args.insert(args.end(), {"--set", "contact.kinetic_law=\"no_reversal\"", "-o", "capped.h5"});
  const Result capped = run(args);
  EXPECT_EQ(capped.status, 0) << capped.err;
}

TEST_F(Cli, InfiniteStaticFrictionIsStoredAndReadBack) {
  // contact.mu_stat = inf (never slides): the run takes it, /parameters holds inf, and the
  // stored scene text reads back to inf (what --resume and the analysis parse).
  const Result r = run({"run", "small.toml", "-o", "inf.h5", "-q", "--set", "contact.mu_stat=inf"});
  ASSERT_EQ(r.status, 0) << r.err;
  const TrajectoryReader reader = TrajectoryReader::open(path("inf.h5"));
  EXPECT_EQ(std::get<double>(reader.parameters().at("mu_stat")),
            std::numeric_limits<double>::infinity());
  EXPECT_EQ(parse_scene(reader.scene_text(), "stored").model.mu_stat,
            std::numeric_limits<double>::infinity());
}

TEST_F(Cli, SameSeedSameBits) {
  ASSERT_EQ(run({"run", "small.toml", "-o", "a.h5", "-q"}).status, 0);
  ASSERT_EQ(run({"run", "small.toml", "-o", "b.h5", "-q"}).status, 0);
  ASSERT_EQ(run({"run", "small.toml", "-o", "c.h5", "-q", "--set", "run.seed=2"}).status, 0);
  EXPECT_EQ(last_frame_bits(path("a.h5")), last_frame_bits(path("b.h5")));
  EXPECT_NE(last_frame_bits(path("a.h5")), last_frame_bits(path("c.h5")));
}

TEST_F(Cli, ClusterSolvesDoNotDependOnTheThreadCount) {
  // Each cluster is solved independently and written to its own segments, so 1 and 2 threads
  // give the same bits (README states this).
  ASSERT_EQ(run({"run", "small.toml", "-o", "a.h5", "-q", "--threads", "1"}).status, 0);
  ASSERT_EQ(run({"run", "small.toml", "-o", "b.h5", "-q", "--threads", "2"}).status, 0);
  EXPECT_EQ(last_frame_bits(path("a.h5")), last_frame_bits(path("b.h5")));
}

TEST_F(Cli, KilledRunStillOpensAndResumesToTheSameBits) {
  ASSERT_EQ(run({"run", "small.toml", "-o", "whole.h5", "-q"}).status, 0);
  // Without a terminal the run logs every 5%; kill -9 it at 50%.
  const Result killed = run({"run", "small.toml", "-o", "cut.h5"}, "(50%)", SIGKILL);
  ASSERT_EQ(killed.status, 128 + SIGKILL) << killed.err;
  {
    const TrajectoryReader reader = TrajectoryReader::open(path("cut.h5"));
    const auto cp = reader.read_checkpoint();
    ASSERT_TRUE(cp.has_value());
    EXPECT_GE(reader.frames(), cp->frames);
    EXPECT_LT(cp->state.strain, 0.4);
    for (std::int64_t k = 0; k < cp->frames; ++k) (void)reader.read_frame(k);  // all readable
  }
  const Result resumed = run({"run", "small.toml", "-o", "cut.h5", "-q", "--resume"});
  ASSERT_EQ(resumed.status, 0) << resumed.err;
  EXPECT_EQ(last_frame_bits(path("cut.h5")), last_frame_bits(path("whole.h5")));
  EXPECT_EQ(TrajectoryReader::open(path("cut.h5")).frames(),
            TrajectoryReader::open(path("whole.h5")).frames());
}

TEST_F(Cli, ResumeWithALargerStrainExtendsTheRunToTheSameBits) {
  // A run to strain 0.2 (a checkpoint of the run to 0.4: checkpoint_every 0.02), resumed with
  // run.strain = 0.4, takes the steps the run to 0.4 takes: the same last frame bit for bit, the
  // same frames, and /parameters then names the new end.
  ASSERT_EQ(run({"run", "small.toml", "-o", "whole.h5", "-q"}).status, 0);
  ASSERT_EQ(run({"run", "small.toml", "-o", "part.h5", "-q", "--set", "run.strain=0.2"}).status, 0);
  const Result extended = run({"run", "small.toml", "-o", "part.h5", "--resume", "--set",
                               "run.strain=0.4"});
  ASSERT_EQ(extended.status, 0) << extended.err;
  EXPECT_NE(extended.err.find("was started to strain 0.2; run.strain = 0.4 extends it"),
            std::string::npos) << extended.err;
  EXPECT_EQ(last_frame_bits(path("part.h5")), last_frame_bits(path("whole.h5")));
  const TrajectoryReader part = TrajectoryReader::open(path("part.h5"));
  EXPECT_EQ(part.frames(), TrajectoryReader::open(path("whole.h5")).frames());
  EXPECT_EQ(std::get<double>(part.parameters().at("strain")), 0.4);
  EXPECT_NE(part.scene_text().find("strain = 0.4"), std::string::npos);
  // A strain the run has already reached is refused, saying where it is; other keys still must
  // match the stored scene.
  const Result shorter = run({"run", "small.toml", "-o", "whole.h5", "-q", "--resume", "--set",
                              "run.strain=0.3"});
  EXPECT_EQ(shorter.status, 2);
  EXPECT_NE(shorter.err.find("already at strain 0.4"), std::string::npos) << shorter.err;
  const Result other = run({"run", "small.toml", "-o", "part.h5", "-q", "--resume", "--set",
                            "run.strain=0.6", "--set", "contact.mu_stat=5"});
  EXPECT_EQ(other.status, 2);
  EXPECT_NE(other.err.find("differs from the scene"), std::string::npos) << other.err;
}

TEST_F(Cli, PolydisperseRunRepeatsOnTwoThreadsAndAfterAKilledResume) {
  // The small scene as fibers of 3 and 7 segments (half each): the same bits on 1 and 2
  // threads, and after kill -9 at 50 % and --resume.
  const std::vector<std::string> bimodal = {"--set", "classes.fraction=[0.5, 0.5]", "--set",
                                            "classes.segments=[3, 7]"};
  auto with = [](std::vector<std::string> a, const std::vector<std::string>& b) {
    a.insert(a.end(), b.begin(), b.end());
    return a;
  };
  ASSERT_EQ(run(with({"run", "small.toml", "-o", "one.h5", "-q"}, bimodal)).status, 0);
  ASSERT_EQ(run(with({"run", "small.toml", "-o", "two.h5", "-q", "--threads", "2"}, bimodal)).status,
            0);
  EXPECT_EQ(last_frame_bits(path("one.h5")), last_frame_bits(path("two.h5")));
  EXPECT_EQ(TrajectoryReader::open(path("one.h5")).fiber_lengths(),
            (std::vector<int>{3, 3, 3, 3, 7, 7, 7, 7}));
  const Result killed = run(with({"run", "small.toml", "-o", "cut.h5"}, bimodal), "(50%)", SIGKILL);
  ASSERT_EQ(killed.status, 128 + SIGKILL) << killed.err;
  const Result resumed = run(with({"run", "small.toml", "-o", "cut.h5", "-q", "--resume"}, bimodal));
  ASSERT_EQ(resumed.status, 0) << resumed.err;
  EXPECT_EQ(last_frame_bits(path("cut.h5")), last_frame_bits(path("one.h5")));
  const Result analysis = run({"analyze", "one.h5"});
  ASSERT_EQ(analysis.status, 0) << analysis.err;
  EXPECT_NE(analysis.out.find("class 1       N_seg 7, 4 fibers"), std::string::npos) << analysis.out;
}

TEST_F(Cli, StepsTakenInSubstepsRepeatAcrossThreadCountsAndAResume) {
  // 24 fibers at gammadot dt = 0.01 with a limit of 0.02 h_c: many steps are split
  // (run.max_approach). Whether a step is split depends only on the state and the solves, so
  // threads and a resume change nothing.
  const std::vector<std::string> dense = {"--set", "suspension.fibers=24", "--set", "run.dt=0.01"};
  auto with = [](std::vector<std::string> a, const std::vector<std::string>& b) {
    a.insert(a.end(), b.begin(), b.end());
    return a;
  };
  const std::vector<std::string> split = with(dense, {"--set", "run.max_approach=0.02"});
  ASSERT_EQ(run(with({"run", "small.toml", "-o", "one.h5", "-q", "--threads", "1"}, split)).status, 0);
  ASSERT_EQ(run(with({"run", "small.toml", "-o", "two.h5", "-q", "--threads", "2"}, split)).status, 0);
  ASSERT_EQ(run(with({"run", "small.toml", "-o", "never.h5", "-q", "--set", "run.max_approach=0"},
                     dense)).status,
            0);
  EXPECT_EQ(last_frame_bits(path("one.h5")), last_frame_bits(path("two.h5")));
  EXPECT_NE(last_frame_bits(path("one.h5")), last_frame_bits(path("never.h5")))
      << "no step was split: the test checks nothing";
  const Result killed = run(with({"run", "small.toml", "-o", "cut.h5"}, split), "(50%)", SIGKILL);
  ASSERT_EQ(killed.status, 128 + SIGKILL) << killed.err;
  const Result resumed = run(with({"run", "small.toml", "-o", "cut.h5", "-q", "--resume"}, split));
  ASSERT_EQ(resumed.status, 0) << resumed.err;
  EXPECT_EQ(last_frame_bits(path("cut.h5")), last_frame_bits(path("one.h5")));
}

TEST_F(Cli, InterruptWritesACheckpointAndResumeFinishes) {
  ASSERT_EQ(run({"run", "small.toml", "-o", "whole.h5", "-q"}).status, 0);
  const Result stopped = run({"run", "small.toml", "-o", "cut.h5"}, "(30%)", SIGINT);
  EXPECT_EQ(stopped.status, 128 + SIGINT) << stopped.err;
  EXPECT_NE(stopped.err.find("--resume"), std::string::npos) << stopped.err;
  // The checkpoint carries the wall time of the steps before it, and the resumed run adds its
  // own: the run's total is both parts, not the last process's alone.
  const auto cut = TrajectoryReader::open(path("cut.h5")).read_checkpoint();
  ASSERT_TRUE(cut.has_value());
  ASSERT_EQ(cut->extras.doubles.count(kCheckpointWallSeconds), 1u);
  const double before = cut->extras.doubles.at(kCheckpointWallSeconds).at(0);
  EXPECT_GT(before, 0.0);
  // What is drawn at the end is not part of the run: the resumed part may ask for snapshots.
  const Result resumed = run({"run", "small.toml", "-o", "cut.h5", "-q", "--resume", "--set",
                              "render.snapshots=last", "--set", "render.width=32", "--set",
                              "render.height=32"});
  ASSERT_EQ(resumed.status, 0) << resumed.err;
  EXPECT_EQ(last_frame_bits(path("cut.h5")), last_frame_bits(path("whole.h5")));
  const auto wall_of = [&](const std::string& file, const char* name) {
    return std::get<double>(TrajectoryReader::open(path(file)).read_analysis()->attributes.at(name));
  };
  const double since = wall_of("cut.h5", kRunWallSeconds);
  EXPECT_NEAR(wall_of("cut.h5", kRunWallSecondsTotal), before + since, 1e-9 * (before + since));
  // A run in one process: its total is its own time.
  EXPECT_EQ(wall_of("whole.h5", kRunWallSecondsTotal), wall_of("whole.h5", kRunWallSeconds));
#ifdef FLOCSIM_HAVE_RENDER
  // The report's wall time is the run's, every attempt, not its last process's.
  ASSERT_EQ(run({"report", "cut.h5", "-o", "rep", "--size", "32x32", "--max-frames", "2"}).status, 0);
  std::stringstream page;
  page << std::ifstream(path("rep/index.html")).rdbuf();
  char wall[96];
  std::snprintf(wall, sizeof wall, "%.1f s in all (%.1f s since the last resume)", before + since, since);
  EXPECT_NE(page.str().find(wall), std::string::npos) << wall;
  int pngs = 0;
  for (const auto& e : fs::directory_iterator(path("cut_snapshots")))
    pngs += e.path().extension() == ".png" ? 1 : 0;
  EXPECT_EQ(pngs, 1);
#endif
}

// --resume refuses a scene whose overrides differ from the stored ones, so the hint repeats them.
TEST_F(Cli, InterruptHintRepeatsTheOverridesAndResumesWithThem) {
  const Result stopped = run({"run", "small.toml", "--set", "run.seed=3", "--set", "name=a b",
                              "--set", "description=it's", "-o", "cut.h5"},
                             "(30%)", SIGINT);
  ASSERT_EQ(stopped.status, 128 + SIGINT) << stopped.err;
  // Shell-quoted where needed: a space in single quotes, a single quote as '\''.
  EXPECT_NE(stopped.err.find("small.toml --set run.seed=3 --set 'name=a b' "
                             "--set 'description=it'\\''s' -o cut.h5 --resume"),
            std::string::npos)
      << stopped.err;
  EXPECT_EQ(run({"run", "small.toml", "-o", "cut.h5", "-q", "--resume"}).status, 2);
  // Not quiet: the resumed part logs from the next 5 % on, with no line at the resume point.
  const Result resumed = run({"run", "small.toml", "--set", "run.seed=3", "--set", "name=a b",
                              "--set", "description=it's", "-o", "cut.h5", "--resume"});
  EXPECT_EQ(resumed.status, 0) << resumed.err;
  const std::regex line(R"(  strain \S+ / \S+ \((\d+)%\))");
  std::vector<int> logged;
  for (auto it = std::sregex_iterator(resumed.err.begin(), resumed.err.end(), line);
       it != std::sregex_iterator(); ++it)
    logged.push_back(std::stoi((*it)[1]));
  ASSERT_FALSE(logged.empty()) << resumed.err;
  EXPECT_GE(logged.front(), 35) << "a line at the resume point (30 %+): " << resumed.err;
  EXPECT_EQ(logged.back(), 100) << resumed.err;
}

TEST_F(Cli, BadSceneIsExitTwoWithFileLineKeyValue) {
  write("bad.toml", std::string(kSmallScene) + "\n[fiber]\n");  // duplicate table
  write("typo.toml", "[fiber]\nstifness = 0.05\n");
  const Result r = run({"run", "typo.toml"});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("typo.toml:2"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("fiber.stifness"), std::string::npos) << r.err;
  const Result range = run({"run", "small.toml", "--set", "contact.mu_stat=-1"});
  EXPECT_EQ(range.status, 2);
  EXPECT_NE(range.err.find("contact.mu_stat"), std::string::npos) << range.err;
  EXPECT_EQ(run({"run", "bad.toml"}).status, 2);
  EXPECT_EQ(run({"run", "missing.toml"}).status, 2);
  EXPECT_EQ(run({"frobnicate"}).status, 2);
}

// Values that a plain range check would let through, each refused before any work: exit 2, a
// message naming the key, the value and what is allowed, and no trajectory written.
TEST_F(Cli, BadValuesAreRefusedBeforeAnyWork) {
  struct Case {
    std::vector<std::string> sets;
    std::string key, value, allowed;
  };
  const std::vector<Case> cases = {
      {{"run.strain=1e18"}, "run.strain", "1e+18", "at most 1e+12 steps of run.dt"},
      {{"run.frame_every=1e308"}, "run.frame_every", "1e+308", "a strain in (0, 1e+12 run.dt"},
      {{"run.checkpoint_every=1e308"}, "run.checkpoint_every", "1e+308",
       "a strain in (0, 1e+12 run.dt"},
      {{"run.dt=1e-300"}, "run.dt", "1e-300", "a number in [1e-8, 0.1]"},
      {{"suspension.fibers=0", "suspension.concentration=1e12"}, "suspension.concentration",
       "1000000000000", "nL^3 at most"},
      {{"render.snapshots=last", "render.width=10000"}, "render.width", "10000",
       "an integer in [16, 8192]"},
      {{"name=../x"}, "name", "\"../x\"", "a file name"},
      {{"name=/tmp/flocsim-cli-test-x"}, "name", "\"/tmp/flocsim-cli-test-x\"", "a file name"},
      {{"name=\"\""}, "name", "\"\"", "a file name"},
  };
  for (const Case& c : cases) {
    std::vector<std::string> args{"run", "small.toml"};
    for (const std::string& set : c.sets) args.insert(args.end(), {"--set", set});
    const Result r = run(args);
    const std::string what = "--set " + c.sets.back() + ": " + r.err;
    EXPECT_EQ(r.status, 2) << what;
    EXPECT_NE(r.err.find(c.key + " = " + c.value), std::string::npos) << what;
    EXPECT_NE(r.err.find("allowed: " + c.allowed), std::string::npos) << what;
    EXPECT_EQ(r.err.find("bad_alloc"), std::string::npos) << what;
  }
  // Nothing was written: not the scene's default output, not the paths the names pointed to.
  EXPECT_FALSE(fs::exists(path("small.h5")));
  EXPECT_FALSE(fs::exists(dir_.parent_path() / "x.h5"));
  EXPECT_FALSE(fs::exists("/tmp/flocsim-cli-test-x.h5"));
}

TEST_F(Cli, AnalyzeRefusesAWindowThatIsNoStrain) {
  ASSERT_EQ(run({"run", "small.toml", "-o", "a.h5", "-q"}).status, 0);
  for (const char* from : {"-1", "nan", "inf", "-0.5", "x"}) {
    const Result r = run({"analyze", "a.h5", "--from", from});
    EXPECT_EQ(r.status, 2) << "--from " << from << ": " << r.err;
    EXPECT_NE(r.err.find("--from"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(from), std::string::npos) << r.err;
  }
  const Result past = run({"analyze", "a.h5", "--from", "0.5"});  // the run ends at strain 0.4
  EXPECT_EQ(past.status, 2) << past.err;
  EXPECT_NE(past.err.find("--from = 0.5"), std::string::npos) << past.err;
  EXPECT_NE(past.err.find("a strain in [0, run.strain = 0.4]"), std::string::npos) << past.err;
  EXPECT_EQ(run({"analyze", "a.h5", "--from", "0"}).status, 0);
}

TEST_F(Cli, RunRefusesToOverwriteATrajectoryUnlessForced) {
  ASSERT_EQ(run({"run", "small.toml", "-o", "a.h5", "-q"}).status, 0);
  const auto before = last_frame_bits(path("a.h5"));
  const auto written = fs::last_write_time(path("a.h5"));
  const Result again = run({"run", "small.toml", "-o", "a.h5", "-q", "--set", "run.seed=2"});
  EXPECT_EQ(again.status, 2) << again.err;
  EXPECT_NE(again.err.find("a.h5 exists"), std::string::npos) << again.err;
  EXPECT_NE(again.err.find("--force"), std::string::npos) << again.err;
  EXPECT_NE(again.err.find("--resume"), std::string::npos) << again.err;
  EXPECT_EQ(fs::last_write_time(path("a.h5")), written);  // not touched
  EXPECT_EQ(last_frame_bits(path("a.h5")), before);
  // The default output, <name>.h5, is protected the same way.
  ASSERT_EQ(run({"run", "small.toml", "-q"}).status, 0);
  EXPECT_EQ(run({"run", "small.toml", "-q"}).status, 2);
  // --resume of a finished run is allowed (it has nothing left to do), and --force replaces.
  EXPECT_EQ(run({"run", "small.toml", "-o", "a.h5", "-q", "--resume"}).status, 0);
  const Result forced =
      run({"run", "small.toml", "-o", "a.h5", "-q", "--force", "--set", "run.seed=2"});
  ASSERT_EQ(forced.status, 0) << forced.err;
  EXPECT_NE(last_frame_bits(path("a.h5")), before);
}

TEST_F(Cli, OverfullBoxFailsFastSayingWhatToChange) {
  const Result r = run({"run", "small.toml", "--set", "suspension.fibers=3000"});
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("suspension.concentration"), std::string::npos) << r.err;
}

TEST_F(Cli, InstabilityStopsWithExitThreeAndKeepsTheCheckpoint) {
  // Explicit joint torques at S_eff = 1 are stable for gammadot dt < 2.7e-5 (bench/README.md);
  // 0.05 is 1800 times that.
  const Result r = run({"run", "small.toml", "-o", "bad.h5", "--set", "run.dt=0.05",
                        "--set", "run.bending=explicit", "--set", "fiber.stiffness=1",
                        "--set", "run.strain=20", "--set", "analysis.from_strain=1"});
  EXPECT_EQ(r.status, 3) << r.err;
  EXPECT_NE(r.err.find("instability at step"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("fiber"), std::string::npos) << r.err;
  const TrajectoryReader reader = TrajectoryReader::open(path("bad.h5"));
  EXPECT_TRUE(reader.read_checkpoint().has_value());
}

TEST_F(Cli, InfoAndAnalyzeJson) {
  ASSERT_EQ(run({"run", "small.toml", "-o", "a.h5", "-q"}).status, 0);
  const Result info = run({"info", "a.h5"});
  ASSERT_EQ(info.status, 0) << info.err;
  EXPECT_NE(info.out.find("segments_per_fiber"), std::string::npos);
  EXPECT_NE(info.out.find("strain reached"), std::string::npos);
  // 8 fibers of L = 150 b in a box of 225 b: nL^3 = 8 (2/3)^3 = 2.370, N = (pi/6) 2.370 = 1.241;
  // theta_eq 0.8 with l = 15: b/R_U = (2/15) tan(0.2) = 0.027028.
  EXPECT_NE(info.out.find("nL^3 2.37, crowding factor N 1.241"), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("b/R_U 0.027028"), std::string::npos) << info.out;
  const Result json = run({"analyze", "a.h5", "--json", "--from", "0.1"});
  ASSERT_EQ(json.status, 0) << json.err;
  for (const char* key : {"\"g_001L\"", "\"flocculated\"", "\"n_c\"", "\"steady\"", "\"eta_sp\"",
                          "\"pp\"", "\"from_strain\": 0.1", "\"frames\"", "\"flocs\""})
    EXPECT_NE(json.out.find(key), std::string::npos) << key << " in " << json.out;
}

TEST_F(Cli, AnalyzePoolsRealisationsAndRefusesOtherSuspensions) {
  ASSERT_EQ(run({"run", "small.toml", "-o", "s1.h5", "-q"}).status, 0);
  ASSERT_EQ(run({"run", "small.toml", "-o", "s2.h5", "-q", "--set", "run.seed=2"}).status, 0);
  // The first-bin pairs of each run, as its own analysis counts them.
  auto first_bin_pairs = [](const std::string& json) {
    std::smatch m;
    EXPECT_TRUE(std::regex_search(json, m, std::regex("\"g_001L_pairs\": ([0-9]+)"))) << json;
    return m.empty() ? -1L : std::stol(m[1]);
  };
  const long p1 = first_bin_pairs(run({"analyze", "s1.h5", "--json", "--from", "0"}).out);
  const long p2 = first_bin_pairs(run({"analyze", "s2.h5", "--json", "--from", "0"}).out);
  const Result pooled = run({"analyze", "s1.h5", "s2.h5", "--json", "--from", "0"});
  ASSERT_EQ(pooled.status, 0) << pooled.err;
  EXPECT_EQ(pooled.out.rfind("{\"realisations\": 2, \"files\": [\"s1.h5\", \"s2.h5\"], "
                             "\"seeds\": [1, 2]", 0), 0u) << pooled.out;
  EXPECT_EQ(first_bin_pairs(pooled.out), p1 + p2) << pooled.out;
  const Result text = run({"analyze", "s1.h5", "s2.h5", "--from", "0"});
  ASSERT_EQ(text.status, 0) << text.err;
  for (const char* line : {"flocsim analyze s1.h5", "flocsim analyze s2.h5", "pooled",
                           "realisations  2 (seeds 1, 2)"})
    EXPECT_NE(text.out.find(line), std::string::npos) << line << " in " << text.out;

  ASSERT_EQ(run({"run", "small.toml", "-o", "f.h5", "-q", "--set", "run.seed=3",
                 "--set", "contact.mu_stat=0"}).status, 0);
  const Result other = run({"analyze", "s1.h5", "f.h5", "--from", "0.3"});
  EXPECT_EQ(other.status, 2);
  EXPECT_NE(other.err.find("f.h5 is not a realisation of the suspension of s1.h5: mu_stat"),
            std::string::npos) << other.err;
  // Refused before anything is written: s1.h5 keeps the analysis from strain 0.
  const auto kept = TrajectoryReader::open(path("s1.h5")).read_analysis();
  ASSERT_TRUE(kept.has_value());
  EXPECT_EQ(std::get<double>(kept->attributes.at("from_strain")), 0.0);
  const Result twice = run({"analyze", "s1.h5", "s1.h5"});
  EXPECT_EQ(twice.status, 2);
  EXPECT_NE(twice.err.find("both have seed 1"), std::string::npos) << twice.err;
}

TEST_F(Cli, RenderAndSheetWritePngs) {
  ASSERT_EQ(run({"run", "small.toml", "-o", "a.h5", "-q"}).status, 0);
  const Result r = run({"render", "a.h5", "--frames", "0:20:10", "--size", "64x48", "--out", "png"});
  ASSERT_EQ(r.status, 0) << r.err;
  for (const char* name : {"png/frame_00000.png", "png/frame_00010.png", "png/frame_00020.png"})
    EXPECT_TRUE(fs::exists(path(name))) << name;
  EXPECT_FALSE(fs::exists(path("png/frame_00005.png")));
  EXPECT_EQ(run({"render", "a.h5", "--frames", "5:99"}).status, 2);  // past the last frame
  EXPECT_EQ(run({"render", "a.h5", "--size", "big"}).status, 2);
  const Result sheet = run({"sheet", "a.h5", "a.h5", "--size", "64x64", "-o", "sheet.png"});
  ASSERT_EQ(sheet.status, 0) << sheet.err;
  EXPECT_TRUE(fs::exists(path("sheet.png")));
  // Frames of one run (a floc forming), captioned with g over a trailing window of strain.
  const Result frames = run({"sheet", "a.h5", "--frames", "0,10:20:10", "--g-window", "5",
                             "--size", "64x64", "-o", "forming.png"});
  ASSERT_EQ(frames.status, 0) << frames.err;
  EXPECT_NE(frames.out.find("3 panels"), std::string::npos) << frames.out;
  EXPECT_TRUE(fs::exists(path("forming.png")));
  const Result two = run({"sheet", "a.h5", "a.h5", "--frames", "0", "-o", "x.png"});
  EXPECT_EQ(two.status, 2);
  EXPECT_NE(two.err.find("--frames draws frames of one trajectory"), std::string::npos) << two.err;
  const Result labels = run({"sheet", "a.h5", "--frames", "0,10", "--labels", "one", "-o", "x.png"});
  EXPECT_EQ(labels.status, 2);
  EXPECT_NE(labels.err.find("1 labels for 2 frames"), std::string::npos) << labels.err;
  EXPECT_EQ(run({"sheet", "a.h5", "--frames", "0,,10", "-o", "x.png"}).status, 2);
  const Result g = run({"render", "a.h5", "--frames", "20", "--g-window", "10", "--size", "64x48",
                        "--out", "png_g"});
  ASSERT_EQ(g.status, 0) << g.err;
  EXPECT_TRUE(fs::exists(path("png_g/frame_00020.png")));
}

// A sequence drawn side by side: three processes write the same pictures, byte for byte, as one
// (each frame is drawn alone, and llvmpipe's pictures do not depend on its thread count), with
// floc colours tracked over the whole run; a frame that cannot be written fails the command
// whichever process drew it.
TEST_F(Cli, RenderSideBySideWritesTheSameFrames) {
  ASSERT_EQ(run({"run", "small.toml", "-o", "a.h5", "-q"}).status, 0);
  for (const char* processes : {"1", "3"}) {
    const Result r = run({"render", "a.h5", "--frames", "0:20:2", "--size", "64x48", "--color",
                          "floc", "--processes", processes, "--out",
                          std::string("side_") + processes});
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.out.find("11 frames"), std::string::npos) << r.out;
  }
  auto bytes = [&](const std::string& name) {
    std::ifstream in(path(name), std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  for (int k = 0; k <= 20; k += 2) {
    char name_buffer[32];
    std::snprintf(name_buffer, sizeof name_buffer, "frame_%05d.png", k);
    const std::string name = name_buffer;
    const std::string one = bytes("side_1/" + name);
    EXPECT_FALSE(one.empty()) << name;
    EXPECT_EQ(one, bytes("side_3/" + name)) << name;
  }
  // Frame 10 is the sixth of the range, so the third process draws it.
  fs::create_directories(path("blocked/frame_00010.png"));
  const Result blocked = run({"render", "a.h5", "--frames", "0:20:2", "--size", "64x48",
                              "--processes", "3", "--out", "blocked"});
  EXPECT_NE(blocked.status, 0);
  EXPECT_NE(blocked.err.find("renderer process 3 of 3"), std::string::npos) << blocked.err;
  EXPECT_NE(blocked.err.find("frame_00010.png"), std::string::npos) << blocked.err;
  EXPECT_NE(blocked.err.find("1 of 3 renderer processes failed"), std::string::npos) << blocked.err;
}

}  // namespace
}  // namespace flocsim
