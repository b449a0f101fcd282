// `flocsim run` from a given configuration ([initial]): a run's frame, or the text format, is the
// new run's first frame bit for bit; a resumed run does not read the file again; bad files stop
// with exit status 2 naming the file; the shipped star scene runs and its star is one floc; a
// floc extracted from a run (`flocsim extract`) starts a run of that floc alone.
#include <sys/wait.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "cli_fixture.h"
#include "io/configuration_file.h"
#include "io/h5md.h"

namespace flocsim {
namespace {

// 8 fibers of the paper's kind to strain 1 in frames of 0.5: the last frame is at a whole strain.
const char* kFirstScene = R"(name = "first"
[fiber]
segments = 5
aspect_ratio = 75
[suspension]
box = 1.5
fibers = 8
[run]
dt = 1e-3
strain = 1
frame_every = 0.5
checkpoint_every = 0.5
[render]
snapshots = "none"
)";

// The same fibers, started from a file; N_fib and the box are the file's.
std::string from_file_scene(const std::string& file, int frame = -1) {
  return "[fiber]\nsegments = 5\naspect_ratio = 75\n[run]\ndt = 1e-3\nstrain = 0.01\n"
         "frame_every = 0.01\ncheckpoint_every = 0.01\n[render]\nsnapshots = \"none\"\n"
         "[initial]\nconfiguration = \"file\"\nfile = \"" + file + "\"\nframe = " +
         std::to_string(frame) + "\n";
}

struct Result {
  int status = -1;
  std::string out, err;
};

class InitialConfigurationCli : public test::CliFolderTest {
 protected:
  Result run(const std::string& args) const {
    const std::string command = "cd '" + dir_.string() + "' && '" + test::kFlocsimBinary + "' " +
                                args + " > stdout.txt 2> stderr.txt";
    const int status = std::system(command.c_str());
    Result r;
    r.status = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    r.out = read("stdout.txt");
    r.err = read("stderr.txt");
    return r;
  }
  std::string read(const std::string& name) const {
    std::ifstream in(path(name));
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
  }
};

bool same_bits(const State& a, const State& b) {
  return a.segments() == b.segments() &&
         std::memcmp(a.r.data(), b.r.data(), a.r.size() * sizeof(Vec3)) == 0 &&
         std::memcmp(a.q.data(), b.q.data(), a.q.size() * sizeof(Quat)) == 0;
}

TEST_F(InitialConfigurationCli, ARunsFrameIsTheNextRunsFirstFrameBitForBit) {
  write("first.toml", kFirstScene);
  ASSERT_EQ(run("run first.toml --quiet").status, 0);
  const TrajectoryReader first = TrajectoryReader::open(path("first.h5"));
  const State last = first.read_state(first.frames() - 1);
  ASSERT_EQ(last.strain, 1.0);

  write("second.toml", from_file_scene("first.h5"));
  const Result second = run("run second.toml --quiet");
  ASSERT_EQ(second.status, 0) << second.err;
  {
    const TrajectoryReader r = TrajectoryReader::open(path("second.h5"));
    EXPECT_TRUE(same_bits(r.read_state(0), last));
    EXPECT_EQ(r.read_state(0).strain, 0.0);
    EXPECT_EQ(r.fibers(), 8);
    EXPECT_EQ(r.box_side(), first.box_side());
  }

  // The text format: the same frame written out and started from.
  {
    std::ofstream out(path("last.txt"));
    write_configuration_text(out, last, first.box_side());
  }
  write("third.toml", from_file_scene("last.txt"));
  ASSERT_EQ(run("run third.toml --quiet").status, 0);
  EXPECT_TRUE(same_bits(TrajectoryReader::open(path("third.h5")).read_state(0), last));

  // Eight fibers at random are not one floc: the verdict a star study bisects on can be false.
  const Result json = run("analyze second.h5 --json");
  EXPECT_NE(json.out.find("\"single_floc\": false"), std::string::npos) << json.out;

  // --resume takes N_fib and the box from the run itself: the file may be gone.
  std::filesystem::remove(path("first.h5"));
  const Result resumed = run("run second.toml --resume --quiet");
  EXPECT_EQ(resumed.status, 0) << resumed.err;
  // ... but not a scene that now contradicts it.
  const Result changed = run("run second.toml --resume --quiet --set suspension.box=2");
  EXPECT_EQ(changed.status, 2);
  EXPECT_NE(changed.err.find("suspension.box = 2"), std::string::npos) << changed.err;
}

TEST_F(InitialConfigurationCli, BadConfigurationsStopWithExitTwoNamingTheFile) {
  write("first.toml", kFirstScene);
  ASSERT_EQ(run("run first.toml --quiet").status, 0);

  write("fraction.toml", from_file_scene("first.h5", 1));
  const Result fraction = run("run fraction.toml --quiet");
  EXPECT_EQ(fraction.status, 2);
  EXPECT_NE(fraction.err.find("first.h5 frame 1 (strain 0.5): its Lees-Edwards offset is 0.5"),
            std::string::npos)
      << fraction.err;

  write("missing.toml", from_file_scene("nowhere.h5"));
  const Result missing = run("run missing.toml --quiet");
  EXPECT_EQ(missing.status, 2);
  EXPECT_NE(missing.err.find("nowhere.h5: cannot open the configuration file"), std::string::npos)
      << missing.err;
  EXPECT_FALSE(std::filesystem::exists(path("missing.h5")));

  // Two straight rigid fibers through each other.
  write("cross.txt", "box 300\n0 150 150 150 0 1 0\n1 150 150 150 1 0 0\n");
  write("cross.toml",
        "[fiber]\nsegments = 1\naspect_ratio = 30\ntheta_eq = 0\nphi_eq = 0\n[run]\nstrain = "
        "0.01\n[render]\nsnapshots = \"none\"\n[initial]\nconfiguration = \"file\"\n"
        "file = \"cross.txt\"\n");
  const Result cross = run("run cross.toml --quiet");
  EXPECT_EQ(cross.status, 2);
  EXPECT_NE(cross.err.find("cross.txt: fibers overlap: segment 0 of fiber 0 and segment 0 of "
                           "fiber 1 overlap (surface gap h = -2 b"),
            std::string::npos)
      << cross.err;
}

TEST_F(InitialConfigurationCli, TheStarSceneRunsAsOneFlocOfFive) {
  const std::string scene = std::string(FLOCSIM_SOURCE_DIR) + "/scenes/fig5_star.toml";
  const Result r = run("run '" + scene +
                       "' --quiet --set run.strain=0.02 --set run.frame_every=0.01 "
                       "--set render.snapshots=none");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("flocs         1 (sizes 5;"), std::string::npos) << r.out;
  const Result json = run("analyze fig5_star.h5 --json");
  ASSERT_EQ(json.status, 0) << json.err;
  EXPECT_NE(json.out.find("\"flocs\": [5]"), std::string::npos) << json.out;
  EXPECT_NE(json.out.find("\"single_floc\": true"), std::string::npos) << json.out;
  // The fiber centres sit on a pentagon of radius star_offset L = 0.1 L: the farthest two are
  // 2 (0.1 L) sin 72 deg = 0.190 L apart.
  EXPECT_NE(json.out.find("\"largest_center_distance_first\": 0.1902"), std::string::npos)
      << json.out;
  const TrajectoryReader t = TrajectoryReader::open(path("fig5_star.h5"));
  EXPECT_EQ(t.fibers(), 5);
  EXPECT_EQ(t.segments_per_fiber(), 7);
}

TEST_F(InitialConfigurationCli, AnExtractedFlocStartsARunOfItAlone) {
  // The saved Fig. 3(a) state: a 93-fiber floc joined to its own image along the flow.
  const std::string state = std::string(FLOCSIM_TEST_DATA_DIR) + "/fig3a_floc_state.h5";
  const Result e = run("extract '" + state + "' -o floc.txt --margin 0.5");
  ASSERT_EQ(e.status, 0) << e.err;
  EXPECT_NE(e.out.find("93 of 160 fibers, cut open"), std::string::npos) << e.out;
  const ConfigurationFile c = read_configuration_file(path("floc.txt"));
  EXPECT_EQ(c.state.fibers(), 93);

  // The floc alone, Fig. 3(a)'s fibers, sheared briefly: every fiber placed, the same floc.
  write("alone.toml",
        "[fiber]\nsegments = 5\naspect_ratio = 75\nstiffness = 0.05\ntheta_eq = 0.8\n"
        "phi_eq = 0.7\n[contact]\nmu_stat = 20\n[run]\ndt = 1e-3\nstrain = 0.02\n"
        "frame_every = 0.01\ncheckpoint_every = 0.01\n[render]\nsnapshots = \"none\"\n"
        "[initial]\nconfiguration = \"file\"\nfile = \"floc.txt\"\n");
  const Result r = run("run alone.toml --quiet");
  ASSERT_EQ(r.status, 0) << r.err;
  {
    const TrajectoryReader t = TrajectoryReader::open(path("alone.h5"));  // closed before analyze
    EXPECT_EQ(t.fibers(), 93);
    EXPECT_DOUBLE_EQ(t.box_side(), c.box_side);
  }
  const Result json = run("analyze alone.h5 --json");
  EXPECT_NE(json.out.find("\"largest_floc_halved_at\": null"), std::string::npos) << json.err;
  const Result text = run("analyze alone.h5");
  EXPECT_NE(text.out.find("the first frame's largest floc holds 93 fibers"), std::string::npos)
      << text.out;

  // A floc the frame does not have: exit 2, saying how many it has.
  const Result missing = run("extract '" + state + "' -o none.txt --floc 40");
  EXPECT_EQ(missing.status, 2);
  EXPECT_NE(missing.err.find("--floc 40"), std::string::npos) << missing.err;
  EXPECT_FALSE(std::filesystem::exists(path("none.txt")));
}

}  // namespace
}  // namespace flocsim
