// Hostile and damaged trajectories: every tool that reads one (info, analyze, render, run
// --resume) refuses it with exit status 2 and a message naming what is wrong, never a signal,
// never a wrong answer read from memory the file does not fill. The damaged files are made
// here from a fresh small run, one damage each.
#include <hdf5.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "io/h5md.h"

namespace flocsim {
namespace {

namespace fs = std::filesystem;

const std::string kBinary = std::string(FLOCSIM_BINARY_DIR) + "/flocsim";

// 40 fibers of 5 segments to strain 0.4 in frames of 0.01: 41 frames, whose positions fill
// several HDF5 chunks (13 frames each), so that damage to one chunk leaves others readable.
const char* kScene = R"(name = "damaged"
[fiber]
segments = 5
aspect_ratio = 75
[suspension]
box = 1.5
fibers = 40
[contact]
mu_stat = 20
[run]
dt = 2e-4
strain = 0.4
frame_every = 0.01
checkpoint_every = 0.2
[analysis]
from_strain = 0.2
[render]
snapshots = "none"
)";

fs::path test_dir() {
  return fs::path(FLOCSIM_BINARY_DIR) / "damaged_file_test";
}

// Exit status of a shell command, or 128 + the signal that ended it.
int status_of(const std::string& command) {
  const int status = std::system((command + " >/dev/null 2>&1").c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

std::string quoted(const fs::path& p) {
  return "'" + p.string() + "'";
}

class DamagedFile : public ::testing::Test {
 protected:
  // The fresh run is made once per flocsim binary: ctest runs each test in its own process,
  // possibly in parallel, so it is written under a name of this process and renamed (atomic).
  static void SetUpTestSuite() {
    fs::create_directories(test_dir());
    fresh_ = test_dir() / "fresh.h5";
    if (fs::exists(fresh_) && fs::last_write_time(fresh_) > fs::last_write_time(kBinary)) return;
    const std::string pid = std::to_string(::getpid());
    const fs::path scene = test_dir() / ("damaged." + pid + ".toml");
    const fs::path run = test_dir() / ("fresh." + pid + ".h5");
    std::ofstream(scene) << kScene;
    ASSERT_EQ(status_of(kBinary + " run " + quoted(scene) + " -q -o " + quoted(run)), 0);
    fs::rename(scene, test_dir() / "damaged.toml");
    fs::rename(run, fresh_);
  }

  // A copy of the fresh run to damage.
  fs::path copy(const std::string& name) const {
    const fs::path p = test_dir() / (name + ".h5");
    fs::copy_file(fresh_, p, fs::copy_options::overwrite_existing);
    return p;
  }

  // Every reading tool refuses `file` with exit status 2.
  static void expect_refused(const fs::path& file) {
    const fs::path out = test_dir() / (file.stem().string() + "_frames");
    EXPECT_EQ(status_of(kBinary + " info " + quoted(file)), 2) << "info " << file;
    EXPECT_EQ(status_of(kBinary + " analyze " + quoted(file)), 2) << "analyze " << file;
    EXPECT_EQ(status_of(kBinary + " render " + quoted(file) + " --frames all --size 32x32 --out " +
                        quoted(out)),
              2)
        << "render " << file;
  }

  static fs::path fresh_;
};

fs::path DamagedFile::fresh_;

// HDF5 edits of a closed file, for making the damage.
struct H5File {
  hid_t id;
  explicit H5File(const fs::path& p) : id(H5Fopen(p.c_str(), H5F_ACC_RDWR, H5P_DEFAULT)) {
    EXPECT_GE(id, 0);
  }
  ~H5File() { H5Fclose(id); }
};

// Replaces dataset `path` by one of `dims` (values 0.5), of the same kind (float or integer).
void replace_dataset(const fs::path& file, const std::string& path,
                     const std::vector<hsize_t>& dims) {
  H5File f(file);
  const hid_t old = H5Dopen2(f.id, path.c_str(), H5P_DEFAULT);
  ASSERT_GE(old, 0) << path;
  const hid_t type = H5Dget_type(old);
  H5Dclose(old);
  ASSERT_GE(H5Ldelete(f.id, path.c_str(), H5P_DEFAULT), 0);
  const hid_t space = H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr);
  const hid_t d = H5Dcreate2(f.id, path.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  ASSERT_GE(d, 0) << path;
  hsize_t n = 1;
  for (hsize_t k : dims) n *= k;
  const std::vector<double> values(n, 0.5);
  EXPECT_GE(H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()), 0);
  H5Dclose(d);
  H5Sclose(space);
  H5Tclose(type);
}

std::vector<hsize_t> dims_of(const fs::path& file, const std::string& path) {
  H5File f(file);
  const hid_t d = H5Dopen2(f.id, path.c_str(), H5P_DEFAULT);
  const hid_t space = H5Dget_space(d);
  std::vector<hsize_t> dims(static_cast<std::size_t>(H5Sget_simple_extent_ndims(space)));
  H5Sget_simple_extent_dims(space, dims.data(), nullptr);
  H5Sclose(space);
  H5Dclose(d);
  return dims;
}

void set_integer_attribute(const fs::path& file, const std::string& object,
                           const std::string& name, std::int64_t value) {
  H5File f(file);
  const hid_t obj = H5Oopen(f.id, object.c_str(), H5P_DEFAULT);
  if (H5Aexists(obj, name.c_str()) > 0) H5Adelete(obj, name.c_str());
  const hid_t space = H5Screate(H5S_SCALAR);
  const hid_t a = H5Acreate2(obj, name.c_str(), H5T_STD_I64LE, space, H5P_DEFAULT, H5P_DEFAULT);
  EXPECT_GE(H5Awrite(a, H5T_NATIVE_INT64, &value), 0);
  H5Aclose(a);
  H5Sclose(space);
  H5Oclose(obj);
}

void overwrite_bytes(const fs::path& file, std::uint64_t offset, std::size_t n) {
  std::fstream f(file, std::ios::in | std::ios::out | std::ios::binary);
  f.seekp(static_cast<std::streamoff>(offset));
  const std::string junk(n, '\xa5');
  f.write(junk.data(), static_cast<std::streamsize>(junk.size()));
}

TEST_F(DamagedFile, FreshRunIsReadByEveryTool) {
  // The baseline the damage is measured against: the same commands succeed on the fresh copy.
  const fs::path p = copy("fresh_copy");
  EXPECT_EQ(status_of(kBinary + " info " + quoted(p)), 0);
  EXPECT_EQ(status_of(kBinary + " analyze " + quoted(p)), 0);
  EXPECT_EQ(status_of(kBinary + " render " + quoted(p) + " --frames last --size 32x32 --out " +
                      quoted(test_dir() / "fresh_frames")),
            0);
  EXPECT_EQ(dims_of(p, "/particles/segments/position/value"), (std::vector<hsize_t>{41, 200, 3}));
}

TEST_F(DamagedFile, OldLayoutFilesStillOpenInEveryTool) {
  // Written before box/edges became a time series and fiber centres a particle group.
  const fs::path p = test_dir() / "old_layout.h5";
  fs::copy_file(std::string(FLOCSIM_TEST_DATA_DIR) + "/metrics/small_run.h5", p,
                fs::copy_options::overwrite_existing);
  ASSERT_EQ(dims_of(p, "/particles/segments/box/edges"), std::vector<hsize_t>{3});
  EXPECT_EQ(status_of(kBinary + " info " + quoted(p)), 0);
  EXPECT_EQ(status_of(kBinary + " analyze " + quoted(p)), 0);
  EXPECT_EQ(status_of(kBinary + " render " + quoted(p) + " --frames last --size 32x32 --out " +
                      quoted(test_dir() / "old_frames")),
            0);
}

TEST_F(DamagedFile, RowsLongerOrShorterThanTheSegmentOrFiberCountAreRefused) {
  const std::vector<std::pair<std::string, std::vector<hsize_t>>> cases = {
      {"/particles/segments/position/value", {41, 204, 3}},
      {"/particles/segments/position/value", {41, 197, 3}},
      {"/particles/segments/position/value", {41, 200, 2}},
      {"/particles/segments/orientation/value", {41, 204, 4}},
      {"/particles/segments/orientation/value", {41, 190, 4}},
      {"/particles/fibers/floc_id/value", {41, 43}},
      {"/particles/fibers/floc_id/value", {41, 39}},
      {"/particles/fibers/position/value", {41, 42, 3}},
      {"/particles/segments/box/edges/value", {41, 3, 4}},
      {"/observables/lees_edwards_offset/value", {45}},
      {"/observables/lees_edwards_offset/value", {41, 2}},
      {"/particles/segments/position/step", {50}},
      {"/particles/segments/fiber_index", {205}},
      {"/particles/segments/fiber_index", {195}},
  };
  int k = 0;
  for (const auto& [path, dims] : cases) {
    SCOPED_TRACE(path);
    const fs::path p = copy("rows" + std::to_string(k++));
    replace_dataset(p, path, dims);
    expect_refused(p);
  }
}

TEST_F(DamagedFile, SegmentsPerFiberThatDisagreesWithFiberIndexIsRefused) {
  // 200 segments: 7 does not divide them, 4 does but not the way fiber_index groups them.
  for (const std::int64_t spf : std::vector<std::int64_t>{7, 4, 0, -1, std::int64_t{1} << 40}) {
    SCOPED_TRACE(spf);
    const fs::path p = copy("spf" + std::to_string(spf < 0 ? 99 : spf % 1000));
    set_integer_attribute(p, "/parameters", "segments_per_fiber", spf);
    expect_refused(p);
  }
}

TEST_F(DamagedFile, ExtentThatClaimsMoreThanTheFileStoresIsRefusedAtOnce) {
  // What a flipped byte in a dataspace does: an extent of 2^40 frames. Reading it would take
  // terabytes; the reader compares it with the bytes stored first.
  for (const char* path : {"/particles/segments/position/step", "/particles/segments/position/value",
                           "/observables/lees_edwards_offset/value"}) {
    SCOPED_TRACE(path);
    const fs::path p = copy(std::string("extent") + std::to_string(std::string(path).size()));
    {
      H5File f(p);
      const hid_t d = H5Dopen2(f.id, path, H5P_DEFAULT);
      const hid_t space = H5Dget_space(d);
      std::vector<hsize_t> dims(static_cast<std::size_t>(H5Sget_simple_extent_ndims(space)));
      H5Sget_simple_extent_dims(space, dims.data(), nullptr);
      dims[0] = hsize_t{1} << 40;
      ASSERT_GE(H5Dset_extent(d, dims.data()), 0);
      H5Sclose(space);
      H5Dclose(d);
    }
    expect_refused(p);
  }
}

TEST_F(DamagedFile, GarbageTruncatedAndEmptyFilesAreRefused) {
  const auto size = fs::file_size(fresh_);
  const fs::path garbage = test_dir() / "garbage.h5";
  {
    std::mt19937_64 random(7);
    std::ofstream out(garbage, std::ios::binary);
    for (std::size_t i = 0; i < size / 8; ++i) {
      const std::uint64_t word = random();
      out.write(reinterpret_cast<const char*>(&word), sizeof word);
    }
  }
  expect_refused(garbage);
  for (const double share : {0.5, 0.9, 0.999}) {
    SCOPED_TRACE(share);
    const fs::path p = copy("truncated" + std::to_string(static_cast<int>(1000 * share)));
    fs::resize_file(p, static_cast<std::uintmax_t>(share * static_cast<double>(size)));
    expect_refused(p);
  }
  const fs::path empty = test_dir() / "empty.h5";
  std::ofstream(empty).close();
  expect_refused(empty);
}

TEST_F(DamagedFile, EightBytesOverwrittenInTheMiddleAreFoundByTheChecksums) {
  const fs::path p = copy("middle");
  overwrite_bytes(p, fs::file_size(p) / 2, 8);
  expect_refused(p);
}

TEST_F(DamagedFile, CorruptChunkIsNamedAndTheFramesBeforeItStayReadable) {
  const fs::path p = copy("chunk");
  // The last chunk of the segment positions: damage in its middle.
  hsize_t first_frame = 0;
  {
    H5File f(p);
    const hid_t d = H5Dopen2(f.id, "/particles/segments/position/value", H5P_DEFAULT);
    const hid_t space = H5Dget_space(d);
    hsize_t chunks = 0;
    ASSERT_GE(H5Dget_num_chunks(d, space, &chunks), 0);
    ASSERT_GE(chunks, 3u) << "the test needs positions in several chunks";
    hsize_t offset[3] = {};
    unsigned mask = 0;
    haddr_t address = 0;
    hsize_t bytes = 0;
    ASSERT_GE(H5Dget_chunk_info(d, space, chunks - 1, offset, &mask, &address, &bytes), 0);
    first_frame = offset[0];
    H5Sclose(space);
    H5Dclose(d);
    overwrite_bytes(p, address + bytes / 2, 8);
  }
  ASSERT_GT(first_frame, 0u);
  const TrajectoryReader r = TrajectoryReader::open(p.string());
  for (std::int64_t k = 0; k < static_cast<std::int64_t>(first_frame); ++k)
    EXPECT_NO_THROW(r.read_frame(k)) << "frame " << k << " lies before the damaged chunk";
  try {
    r.read_frame(r.frames() - 1);
    ADD_FAILURE() << "a frame of the damaged chunk was read";
  } catch (const TrajectoryFormatError& e) {
    EXPECT_NE(std::string(e.what()).find("/particles/segments/position"), std::string::npos)
        << e.what();
  }
  expect_refused(p);
}

TEST_F(DamagedFile, NoOverwrittenWordAnywhereEndsInASignal) {
  // 8 bytes overwritten at 16 places spread over the file: each tool exits 0 (the bytes were
  // unused: freed space, the unused end of a chunk) or 2, never 3 or a signal.
  const auto size = fs::file_size(fresh_);
  int refused = 0;
  for (int i = 0; i < 16; ++i) {
    const std::uint64_t offset = size * static_cast<std::uint64_t>(i) / 16 + 13;
    SCOPED_TRACE(offset);
    const fs::path p = copy("word" + std::to_string(i));
    overwrite_bytes(p, offset, 8);
    for (const char* tool : {" info ", " analyze "}) {
      const int status = status_of(kBinary + tool + quoted(p));
      EXPECT_TRUE(status == 0 || status == 2) << tool << "exited " << status;
      refused += status == 2 ? 1 : 0;
    }
  }
  // Most of the file is frame data under checksums: most damage must be found.
  std::printf("overwritten words refused in %d of 32 tool runs\n", refused);
  EXPECT_GT(refused, 16) << "most damage is found";
}

class DamagedCheckpoint : public DamagedFile {
 protected:
  static int resume(const fs::path& p) {
    return status_of(kBinary + " run " + quoted(test_dir() / "damaged.toml") + " -q -o " +
                     quoted(p) + " --resume");
  }
};

TEST_F(DamagedCheckpoint, WrongShapeIsRefusedOnResume) {
  for (const auto& [path, dims] : std::vector<std::pair<std::string, std::vector<hsize_t>>>{
           {"/checkpoint/position", {207, 3}},
           {"/checkpoint/position", {150, 3}},
           {"/checkpoint/orientation", {200, 3}},
           {"/checkpoint/series_lengths", {3}}}) {
    SCOPED_TRACE(path);
    const fs::path p = copy("checkpoint" + std::to_string(dims[0]) + std::to_string(dims[1]));
    replace_dataset(p, path, dims);
    EXPECT_EQ(resume(p), 2);
    EXPECT_EQ(status_of(kBinary + " info " + quoted(p)), 2);
  }
}

TEST_F(DamagedCheckpoint, StepTheRunCannotHaveTakenIsRefusedOnResume) {
  // 2000 steps make the run: a checkpoint at step 1e12 is no checkpoint of it (it was reported
  // finished), nor one at a negative step or one whose strain is not its step's.
  for (const auto& [name, value] : std::vector<std::pair<std::string, std::int64_t>>{
           {"step", 1000000000000}, {"step", -5}, {"step", 1999}, {"frames", 1000}}) {
    SCOPED_TRACE(name + " = " + std::to_string(value));
    const fs::path p = copy("checkpoint_" + name + std::to_string(value % 1000));
    set_integer_attribute(p, "/checkpoint", name, value);
    EXPECT_EQ(resume(p), 2);
  }
  // The undamaged checkpoint resumes (and finds the run finished).
  EXPECT_EQ(resume(copy("checkpoint_fine")), 0);
}

TEST(SingleFiber, RunSucceedsAndTheAnalysisNamesWhatIsUndefined) {
  const fs::path dir = test_dir() / "single";
  fs::remove_all(dir);  // run refuses to overwrite the trajectory of an earlier test run
  fs::create_directories(dir);
  std::ofstream(dir / "one.toml") << R"(name = "one"
[suspension]
fibers = 1
[run]
dt = 2e-4
strain = 0.1
frame_every = 0.01
[render]
snapshots = "none"
)";
  const fs::path out = dir / "one.h5";
  const std::string run =
      kBinary + " run " + quoted(dir / "one.toml") + " -q --set analysis.from_strain=0.05 -o " +
      quoted(out);
  EXPECT_EQ(status_of(run), 0);
  const std::string json = (dir / "one.json").string();
  EXPECT_EQ(std::system((kBinary + " analyze --json " + quoted(out) + " > " + json).c_str()), 0);
  std::ifstream in(json);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("\"g_001L\": null"), std::string::npos) << text;
  EXPECT_NE(text.find("pairs of fiber centres"), std::string::npos) << text;
  const TrajectoryReader r = TrajectoryReader::open(out.string());
  const auto analysis = r.read_analysis();
  ASSERT_TRUE(analysis.has_value());
  EXPECT_TRUE(analysis->attributes.count("undefined"));
}

}  // namespace
}  // namespace flocsim
