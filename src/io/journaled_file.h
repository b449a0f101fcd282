// Crash-safe HDF5 files: a POSIX virtual file driver with a rollback journal.
//
// HDF5 updates its metadata (object headers, B-trees, heaps, the superblock) in place, so a
// writer killed in the middle of an update leaves a file that may not open at all. This driver
// makes every update since the last commit undoable, the way SQLite's rollback journal does:
//
//   commit:  the writer calls H5Fflush, then commit(): the bytes now in the file are a complete
//            HDF5 file (H5Fflush leaves it as consistent as a close would), and its size
//            becomes `committed_size`.
//   write:   before the first overwrite of any 4 KiB page below committed_size, the page's
//            committed bytes are appended to `<file>.journal` (and fdatasync'ed); writes past
//            committed_size need no record, a rollback cuts them off.
//   crash:   the next opener (the writer's open_append, any reader) finds the journal, puts the
//            saved pages back and truncates the file to committed_size: the file is exactly
//            as it was at the last commit. Records are checksummed, so a record torn by the
//            crash is ignored (its page was not yet overwritten: the record is written first).
//
// The journal is tied to the file by an exclusive flock(2) held while a writer has it open;
// the kernel drops it when the writer dies, so a journal that can be locked belongs to a dead
// writer (on a file system without flock, the file is used unlocked, as HDF5 does with
// HDF5_USE_FILE_LOCKING=FALSE). The file itself stays a plain HDF5 file (no driver info in the
// superblock): readers use HDF5's default driver. fdatasync on the journal before each overwrite,
// on the file at each commit and on the directory when the journal is created are there so that
// a lost machine (power failure) is survived too, not only a killed process.
#pragma once

#include <hdf5.h>

#include <string>

namespace flocsim::journaled_file {

// A new file access property list selecting the journaled driver; the caller closes it.
hid_t access_plist();

// Makes the file's present contents the state a crash rolls back to. Call after H5Fflush on a
// file opened for writing through access_plist().
void commit(hid_t file);

// Makes the next close roll the file back to its last commit instead of committing: for a
// writer that failed halfway through an update.
void discard_on_close(hid_t file);

// The first write to the file that failed since it was opened, "" if none. A failed write is
// kept here rather than reported to HDF5 (which cannot close what it failed to flush); the file
// then takes no more writes and closing rolls it back. commit() throws with this text.
std::string write_error(hid_t file);

// Rolls `path` back to its last commit if its writer died. Throws std::runtime_error if a
// running process has it open for writing. A file without a journal is left alone.
void recover(const std::string& path);

std::string journal_path(const std::string& path);

// Fault injection for crash tests: the n-th write from now to a file or journal (a rollback's
// included) writes half its bytes, then the process kills itself with SIGKILL. 0 disables it.
void kill_at_write(long n);

// Fault injection for error paths: the n-th write from now fails with EIO. 0 disables it.
void fail_at_write(long n);

}  // namespace flocsim::journaled_file
