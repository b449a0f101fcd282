// A write that fails at any point (a full disk, a file-size limit: journaled_file::fail_at_write
// makes the n-th write fail with EIO) is an error the writer reports, never a crash: afterwards
// HDF5 holds no open object (one left behind is what crashed the process at exit, flushed again
// from HDF5's atexit handler), and the file opens at its last commit or is refused as bad input.
#include <hdf5.h>

#include <gtest/gtest.h>

#include "io/h5md.h"
#include "io/journaled_file.h"
#include "trajectory_fixture.h"

namespace flocsim {
namespace {

using test::frame_box;
using test::frame_state;
using test::small_params;

// Creates a trajectory of `frames` frames with a checkpoint after every second one.
void write_run(const std::string& path, const Params& p, std::int64_t frames) {
  TrajectoryWriter w = TrajectoryWriter::create(path, p, "name = \"failing\"\n");
  for (std::int64_t k = 0; k < frames; ++k) {
    const State s = frame_state(p, k);
    w.append_frame(s, frame_box(p, s));
    if (k % 2 == 1) w.write_checkpoint(s);
  }
  w.close();
}

TEST(WriteFailure, EveryFailedWriteLeavesNoOpenObjectAndAReadableOrRefusedFile) {
  test::TempDir dir;
  const Params p = small_params();
  int failures = 0, clean = 0;
  // The first 40 writes of a run in turn (creating the file), then every 5th (frames and
  // checkpoints); past its last write nothing fails and the run must be whole.
  for (long n = 1; n <= 600 && clean < 3; n += n < 40 ? 1 : 5) {
    SCOPED_TRACE(n);
    const std::string path = dir.file("run" + std::to_string(n) + ".h5");
    journaled_file::fail_at_write(n);
    bool failed = false;
    try {
      write_run(path, p, 6);
    } catch (const TrajectoryError&) {
      failed = true;
    }
    journaled_file::fail_at_write(0);
    failures += failed ? 1 : 0;
    clean += failed ? 0 : 1;
    EXPECT_EQ(H5Fget_obj_count(H5F_OBJ_ALL, H5F_OBJ_ALL), 0) << "HDF5 objects left open";
    try {
      const TrajectoryReader r = TrajectoryReader::open(path);
      if (!failed) {
        EXPECT_EQ(r.frames(), 6);
      }
      for (std::int64_t k = 0; k < r.frames(); ++k)
        test::expect_same_state(frame_state(p, k), r.read_state(k));
    } catch (const TrajectoryFormatError& e) {
      EXPECT_TRUE(failed) << e.what();  // a file whose creation failed may be no HDF5 file yet
    }
  }
  EXPECT_GT(failures, 40) << "the injected failures reached the writer";
  EXPECT_EQ(clean, 3);
}

}  // namespace
}  // namespace flocsim
