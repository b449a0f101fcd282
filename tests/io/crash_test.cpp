// Writers killed with SIGKILL: at random moments while writing frames and checkpoints, and at
// every single write of an append session (fault injection). Afterwards the file must open,
// hold every frame up to the last checkpoint bit for bit, and take further frames.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>

#include "io/h5md.h"
#include "io/journaled_file.h"
#include "trajectory_fixture.h"

namespace flocsim {
namespace {

using test::frame_box;
using test::frame_extras;
using test::frame_state;

constexpr int kFramesPerCheckpoint = 3;

FrameObservables frame_observables(const Params& p, std::int64_t k) {
  FrameObservables obs;
  obs.contacts_per_fiber = 0.5 * static_cast<double>(k);
  obs.floc_id.assign(static_cast<std::size_t>(p.N_fib), static_cast<std::int32_t>(k % 7));
  return obs;
}

void append_frames(TrajectoryWriter& w, const Params& p, std::int64_t from, std::int64_t to) {
  for (std::int64_t k = from; k < to; ++k) {
    const State s = frame_state(p, k);
    w.append_frame(s, frame_box(p, s), frame_observables(p, k));
  }
}

// Checks a trajectory whose frame k is frame_state(p, k) and whose checkpoint was taken after
// its last frame; returns the number of frames.
std::int64_t verify_trajectory(const std::string& path, const Params& p) {
  const TrajectoryReader r = TrajectoryReader::open(path);
  EXPECT_FALSE(std::filesystem::exists(journaled_file::journal_path(path)));
  const auto c = r.read_checkpoint();
  if (!c) {
    ADD_FAILURE() << "no checkpoint";
    return -1;
  }
  EXPECT_EQ(r.frames(), c->frames) << "only checkpoints commit in these tests";
  test::expect_same_state(frame_state(p, c->frames - 1), c->state);
  EXPECT_EQ(c->extras.integers, frame_extras(c->frames - 1).integers);
  for (std::int64_t k = 0; k < r.frames(); ++k) {
    SCOPED_TRACE(k);
    test::expect_same_state(frame_state(p, k), r.read_state(k));
    EXPECT_EQ(r.read_frame(k).floc_id, frame_observables(p, k).floc_id);
  }
  EXPECT_EQ(r.read_observable("contacts_per_fiber").values.size(),
            static_cast<std::size_t>(r.frames()));
  EXPECT_EQ(r.read_observable("lees_edwards_offset").values.size(),
            static_cast<std::size_t>(r.frames()));
  return r.frames();
}

// Resumes after a crash: open_append continues at the checkpoint.
void verify_resumes(const std::string& path, const Params& p, std::int64_t frames) {
  {
    TrajectoryWriter w = TrajectoryWriter::open_append(path);
    ASSERT_EQ(w.frames(), frames);
    append_frames(w, p, frames, frames + 2);
    w.write_checkpoint(frame_state(p, frames + 1), frame_extras(frames + 1));
    w.close();
  }
  EXPECT_EQ(verify_trajectory(path, p), frames + 2);
}

// Child: writes frames without end, a checkpoint every kFramesPerCheckpoint, and reports the
// frame count of each checkpoint on `report` once write_checkpoint has returned.
[[noreturn]] void write_until_killed(const std::string& path, const Params& p, int report) {
  try {
    TrajectoryWriter w = TrajectoryWriter::create(path, p, "name = \"crash\"\n");
    for (std::int64_t k = 0;; ++k) {
      append_frames(w, p, k, k + 1);
      if ((k + 1) % kFramesPerCheckpoint == 0) {
        w.write_checkpoint(frame_state(p, k), frame_extras(k));
        const std::int64_t frames = k + 1;
        if (::write(report, &frames, sizeof frames) != sizeof frames) ::_exit(4);
      }
    }
  } catch (...) {
    ::_exit(3);
  }
}

TEST(Crash, WriterKilledAtRandomMomentsLeavesEveryCheckpointedFrame) {
  test::TempDir dir;
  const Params p = test::medium_params();
  std::mt19937 random(20040101);
  for (int trial = 0; trial < 10; ++trial) {
    SCOPED_TRACE(trial);
    const std::string path = dir.file("killed_" + std::to_string(trial) + ".h5");
    int fds[2];
    ASSERT_EQ(::pipe(fds), 0);
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      ::close(fds[0]);
      write_until_killed(path, p, fds[1]);
    }
    ::close(fds[1]);

    // Let it pass 1 to 3 checkpoints, then kill it somewhere in the next one or two.
    const int checkpoints = 1 + trial % 3;
    std::int64_t reported = 0;
    for (int i = 0; i < checkpoints; ++i) {
      ASSERT_EQ(::read(fds[0], &reported, sizeof reported), static_cast<ssize_t>(sizeof reported));
    }
    ::usleep(std::uniform_int_distribution<useconds_t>(0, 60000)(random));
    ::kill(pid, SIGKILL);
    int status = 0;
    ASSERT_EQ(::waitpid(pid, &status, 0), pid);
    ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL)
        << "the writer ended by itself, status " << status;
    std::int64_t later = 0;
    while (::read(fds[0], &later, sizeof later) == static_cast<ssize_t>(sizeof later)) {
      reported = later;
    }
    ::close(fds[0]);

    EXPECT_TRUE(std::filesystem::exists(journaled_file::journal_path(path)));
    const std::int64_t frames = verify_trajectory(path, p);
    EXPECT_GE(frames, reported) << "a reported checkpoint was lost";
    EXPECT_EQ(frames % kFramesPerCheckpoint, 0);
    verify_resumes(path, p, frames);
  }
}

std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void write_bytes(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << bytes;
}

// Runs `body` in a child that kills itself at its n-th write. Returns true if the kill
// happened, false if the child finished first.
template <class F>
bool killed_at_write(long n, F body) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    journaled_file::kill_at_write(n);
    try {
      body();
    } catch (...) {
      ::_exit(3);
    }
    ::_exit(0);
  }
  int status = 0;
  EXPECT_EQ(::waitpid(pid, &status, 0), pid);
  if (WIFEXITED(status)) {
    EXPECT_EQ(WEXITSTATUS(status), 0) << "the child failed at write " << n;
    return false;
  }
  EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL);
  return true;
}

TEST(Crash, AppendSessionKilledAtEveryWriteRollsBackToACheckpoint) {
  test::TempDir dir;
  const Params p = test::small_params();
  const std::string base = dir.file("base.h5");
  {
    TrajectoryWriter w = TrajectoryWriter::create(base, p, "name = \"base\"\n");
    append_frames(w, p, 0, 3);
    w.write_checkpoint(frame_state(p, 2), frame_extras(2));
  }
  const std::string base_bytes = read_bytes(base);
  const std::string path = dir.file("work.h5");
  const std::string journal = journaled_file::journal_path(path);

  // The session: resume, two checkpoints of two frames each, close.
  const auto session = [&] {
    TrajectoryWriter w = TrajectoryWriter::open_append(path);
    append_frames(w, p, 3, 5);
    w.write_checkpoint(frame_state(p, 4), frame_extras(4));
    append_frames(w, p, 5, 7);
    w.write_checkpoint(frame_state(p, 6), frame_extras(6));
    w.close();
  };

  std::map<std::int64_t, int> outcomes;        // frames after the rollback -> how often
  std::string crashed_bytes, crashed_journal;  // a crash with pages to roll back, for below
  long n = 1;
  for (;; ++n) {
    SCOPED_TRACE(n);
    write_bytes(path, base_bytes);
    std::filesystem::remove(journal);
    if (!killed_at_write(n, session)) break;
    if (crashed_journal.size() < read_bytes(journal).size()) {
      crashed_bytes = read_bytes(path);
      crashed_journal = read_bytes(journal);
    }
    const std::int64_t frames = verify_trajectory(path, p);
    ++outcomes[frames];
    if (n % 8 == 0) verify_resumes(path, p, frames);
    if (HasFailure()) break;
  }
  std::printf("append session: %ld writes; rollbacks to 3 / 5 / 7 frames: %d / %d / %d\n", n - 1,
              outcomes[3], outcomes[5], outcomes[7]);
  EXPECT_GT(n, 10) << "the session made too few writes to test anything";
  EXPECT_EQ(outcomes.size(), 3u) << "each checkpoint of the session was hit";
  EXPECT_GT(outcomes[3], 0);
  EXPECT_GT(outcomes[5], 0);
  EXPECT_GT(outcomes[7], 0);

  // A rollback killed at each of its own writes is finished by the next opener.
  ASSERT_GT(crashed_journal.size(), 24u + 24u) << "no crash left pages to roll back";
  for (long m = 1;; ++m) {
    SCOPED_TRACE(m);
    write_bytes(path, crashed_bytes);
    write_bytes(journal, crashed_journal);
    if (!killed_at_write(m, [&] { TrajectoryReader::open(path); })) break;
    verify_trajectory(path, p);
    if (HasFailure()) break;
  }
}

TEST(Crash, WriterThatFailedHalfwayRollsBackOnClose) {
  test::TempDir dir;
  const Params p = test::small_params();
  const std::string path = dir.file("failed.h5");
  {
    TrajectoryWriter w = TrajectoryWriter::create(path, p, "");
    append_frames(w, p, 0, 3);
    w.write_checkpoint(frame_state(p, 2), frame_extras(2));
    append_frames(w, p, 3, 4);
    journaled_file::fail_at_write(2);  // the commit below fails after a write has landed
    EXPECT_THROW(w.flush(), TrajectoryError);
    journaled_file::fail_at_write(0);
    try {
      append_frames(w, p, 4, 5);
      ADD_FAILURE() << "a failed writer took another frame";
    } catch (const TrajectoryError& e) {
      EXPECT_NE(std::string(e.what()).find("earlier write failed"), std::string::npos) << e.what();
    }
  }  // closing a failed writer rolls the file back instead of committing
  EXPECT_EQ(verify_trajectory(path, p), 3);
  verify_resumes(path, p, 3);
}

}  // namespace
}  // namespace flocsim
