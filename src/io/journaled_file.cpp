#include "io/journaled_file.h"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdint>
#include <cstring>
#include <iterator>
#include <stdexcept>
#include <unordered_set>
#include <vector>

namespace flocsim::journaled_file {

namespace {

constexpr std::uint64_t kPageSize = 4096;  // journal granularity [bytes]
constexpr std::array<char, 8> kMagic = {'F', 'L', 'O', 'C', 'J', 'N', 'L', '1'};
constexpr std::size_t kHeaderSize = 8 + 8 + 8;           // magic, committed_size, checksum
constexpr std::size_t kRecordHeaderSize = 8 + 8 + 8;     // offset, length, checksum
constexpr haddr_t kMaxAddress = (haddr_t{1} << 62) - 1;  // well inside off_t

std::atomic<long> writes_until_kill{0};
std::atomic<long> writes_until_failure{0};

// FNV-1a, 64 bit: detects records torn by a crash (not an adversary).
std::uint64_t checksum(const void* data, std::size_t n, std::uint64_t h = 0xcbf29ce484222325ull) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < n; ++i) {
    h ^= p[i];
    h *= 0x100000001b3ull;
  }
  return h;
}

void push_error(const std::string& message) {
  H5Epush2(H5E_DEFAULT, __FILE__, "journaled_file", __LINE__, H5E_ERR_CLS, H5E_VFL,
           H5E_CANTOPENFILE, "%s", message.c_str());
}

// A write that may be the fault-injection point: then half of it lands and the process dies.
bool faulty_pwrite(int fd, const void* data, std::size_t n, off_t offset) {
  if (writes_until_failure.load() > 0 && --writes_until_failure == 0) {
    errno = EIO;
    return false;
  }
  std::size_t length = n;
  bool die = false;
  if (writes_until_kill.load() > 0 && --writes_until_kill == 0) {
    length = n / 2;
    die = true;
  }
  const auto* p = static_cast<const char*>(data);
  std::size_t done = 0;
  while (done < length) {
    const ssize_t w = ::pwrite(fd, p + done, length - done, offset + static_cast<off_t>(done));
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) return false;
    done += static_cast<std::size_t>(w);
  }
  if (die) ::raise(SIGKILL);
  return true;
}

// Reads up to n bytes; past the end of the file the buffer is zero-filled (HDF5's contract).
bool pread_full(int fd, void* data, std::size_t n, off_t offset) {
  auto* p = static_cast<char*>(data);
  std::size_t done = 0;
  while (done < n) {
    const ssize_t r = ::pread(fd, p + done, n - done, offset + static_cast<off_t>(done));
    if (r < 0 && errno == EINTR) continue;
    if (r < 0) return false;
    if (r == 0) {
      std::memset(p + done, 0, n - done);
      break;
    }
    done += static_cast<std::size_t>(r);
  }
  return true;
}

std::uint64_t file_size(int fd) {
  struct stat sb {};
  if (::fstat(fd, &sb) != 0) return 0;
  return static_cast<std::uint64_t>(sb.st_size);
}

// Puts the pages saved in `journal` back into the file `fd` and truncates it to the committed
// size. Idempotent: a crash during a rollback is repaired by the next one.
void roll_back(int fd, const std::string& journal) {
  const int jfd = ::open(journal.c_str(), O_RDONLY | O_CLOEXEC);
  if (jfd < 0) {
    if (errno == ENOENT) return;
    throw std::runtime_error(fmt::format("{}: cannot open: {}", journal, std::strerror(errno)));
  }
  std::array<char, kHeaderSize> header{};
  const std::uint64_t journal_size = file_size(jfd);
  bool valid = journal_size >= kHeaderSize && pread_full(jfd, header.data(), kHeaderSize, 0);
  std::uint64_t committed_size = 0, stored_sum = 0;
  if (valid) {
    std::memcpy(&committed_size, header.data() + 8, 8);
    std::memcpy(&stored_sum, header.data() + 16, 8);
    valid = std::memcmp(header.data(), kMagic.data(), 8) == 0 &&
            stored_sum == checksum(header.data(), 16);
  }
  // An incomplete header: the journal was being reset right after a commit, before any write
  // of the next epoch, so the file is exactly at that commit.
  if (valid) {
    std::uint64_t at = kHeaderSize;
    std::vector<char> page;
    while (at + kRecordHeaderSize <= journal_size) {
      std::array<std::uint64_t, 3> rec{};  // offset, length, checksum
      if (!pread_full(jfd, rec.data(), kRecordHeaderSize, static_cast<off_t>(at))) break;
      const std::uint64_t offset = rec[0], length = rec[1];
      if (length > kPageSize || at + kRecordHeaderSize + length > journal_size) break;  // torn
      page.resize(length);
      if (!pread_full(jfd, page.data(), length, static_cast<off_t>(at + kRecordHeaderSize))) break;
      if (rec[2] != checksum(page.data(), length, checksum(rec.data(), 16))) break;  // torn
      if (!faulty_pwrite(fd, page.data(), length, static_cast<off_t>(offset))) {
        ::close(jfd);
        throw std::runtime_error(
            fmt::format("rolling back from {}: write failed: {}", journal, std::strerror(errno)));
      }
      at += kRecordHeaderSize + length;
    }
    if (::ftruncate(fd, static_cast<off_t>(committed_size)) != 0 || ::fsync(fd) != 0) {
      ::close(jfd);
      throw std::runtime_error(
          fmt::format("rolling back from {}: {}", journal, std::strerror(errno)));
    }
  }
  ::close(jfd);
  ::unlink(journal.c_str());
}

// flock(2) without waiting; false if another open file holds a conflicting lock. Where the
// file system has no locks (some network file systems), the file is used unlocked, as HDF5
// itself does with HDF5_USE_FILE_LOCKING=FALSE: one writer at a time is then the user's care.
bool lock(int fd, int operation) {
  while (::flock(fd, operation | LOCK_NB) != 0) {
    if (errno == EINTR) continue;
    return errno != EWOULDBLOCK && errno != EAGAIN;
  }
  return true;
}

// Makes the journal's directory entry durable: a journal lost with the machine could not undo
// the overwrites it was meant to undo.
bool sync_directory_of(const std::string& path) {
  const auto slash = path.find_last_of('/');
  const std::string dir =
      slash == std::string::npos ? "." : path.substr(0, std::max<std::size_t>(slash, 1));
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return false;
  const bool ok = ::fsync(fd) == 0 || errno == EINVAL;  // EINVAL: the file system cannot sync it
  ::close(fd);
  return ok;
}

// What the driver keeps per open file, apart from the public part HDF5 owns.
struct Journal {
  std::string path;
  std::string journal;
  int fd = -1;          // the HDF5 file
  int journal_fd = -1;  // -1 when opened read-only
  haddr_t eoa = 0;      // end of the address space HDF5 has allocated
  haddr_t eof = 0;      // physical size of the file
  dev_t device = 0;
  ino_t inode = 0;
  std::uint64_t committed_size = 0;
  std::uint64_t journal_end = 0;
  bool discard = false;                           // close rolls back instead of committing
  std::string write_error;                        // the first failed write, "" if none
  std::unordered_set<std::uint64_t> saved_pages;  // pages already in the journal this epoch
};

// Standard layout, so HDF5's H5FD_t* and ours convert into each other.
struct DriverFile {
  H5FD_t pub;
  Journal* j;
};

Journal& journal_of(const H5FD_t* f) {
  return *reinterpret_cast<const DriverFile*>(f)->j;
}

// Starts a new epoch: the file as it is now is what a crash rolls back to.
bool begin_epoch(Journal& j) {
  if (j.eof < j.eoa) {
    // The superblock records eoa; a file shorter than that would not open.
    if (::ftruncate(j.fd, static_cast<off_t>(j.eoa)) != 0) return false;
    j.eof = j.eoa;
  }
  if (::fdatasync(j.fd) != 0) return false;
  j.committed_size = file_size(j.fd);
  j.saved_pages.clear();
  std::array<char, kHeaderSize> header{};
  std::memcpy(header.data(), kMagic.data(), 8);
  std::memcpy(header.data() + 8, &j.committed_size, 8);
  const std::uint64_t sum = checksum(header.data(), 16);
  std::memcpy(header.data() + 16, &sum, 8);
  if (::ftruncate(j.journal_fd, 0) != 0) return false;
  if (!faulty_pwrite(j.journal_fd, header.data(), kHeaderSize, 0)) return false;
  if (::fdatasync(j.journal_fd) != 0) return false;
  j.journal_end = kHeaderSize;
  return true;
}

// Saves the committed bytes of every page touched by [begin, end) not yet saved this epoch.
bool save_pages(Journal& j, std::uint64_t begin, std::uint64_t end) {
  end = std::min(end, j.committed_size);
  if (j.journal_fd < 0 || begin >= end) return true;
  bool saved_any = false;
  std::vector<char> record(kRecordHeaderSize + kPageSize);
  for (std::uint64_t page = begin / kPageSize; page * kPageSize < end; ++page) {
    if (j.saved_pages.count(page)) continue;
    const std::uint64_t offset = page * kPageSize;
    const std::uint64_t length = std::min(kPageSize, j.committed_size - offset);
    char* data = record.data() + kRecordHeaderSize;
    if (!pread_full(j.fd, data, length, static_cast<off_t>(offset))) return false;
    const std::array<std::uint64_t, 2> where = {offset, length};
    const std::uint64_t sum = checksum(data, length, checksum(where.data(), 16));
    std::memcpy(record.data(), where.data(), 16);
    std::memcpy(record.data() + 16, &sum, 8);
    if (!faulty_pwrite(j.journal_fd, record.data(), kRecordHeaderSize + length,
                       static_cast<off_t>(j.journal_end))) {
      return false;
    }
    j.journal_end += kRecordHeaderSize + length;
    j.saved_pages.insert(page);
    saved_any = true;
  }
  // The saved pages must be on disk before the file's pages change.
  return !saved_any || ::fdatasync(j.journal_fd) == 0;
}

H5FD_t* driver_open(const char* name, unsigned flags, hid_t, haddr_t maxaddr) {
  if (!name || !*name || maxaddr == 0 || maxaddr == HADDR_UNDEF) return nullptr;
  const bool writable = (flags & H5F_ACC_RDWR) != 0;
  int o_flags = (writable ? O_RDWR : O_RDONLY) | O_CLOEXEC;
  if (flags & H5F_ACC_CREAT) o_flags |= O_CREAT;
  if (flags & H5F_ACC_EXCL) o_flags |= O_EXCL;
  const int fd = ::open(name, o_flags, 0666);
  if (fd < 0) {
    push_error(fmt::format("{}: cannot open: {}", name, std::strerror(errno)));
    return nullptr;
  }
  // Taken before anything changes: a second writer, or a rollback under a live writer, must
  // not happen.
  if (!lock(fd, writable ? LOCK_EX : LOCK_SH)) {
    push_error(fmt::format("{}: in use by another process", name));
    ::close(fd);
    return nullptr;
  }
  auto* j = new Journal;
  j->path = name;
  j->journal = journal_path(name);
  j->fd = fd;
  try {
    if (writable) {
      roll_back(fd, j->journal);
      if ((flags & H5F_ACC_TRUNC) && ::ftruncate(fd, 0) != 0) {
        throw std::runtime_error(
            fmt::format("{}: cannot truncate: {}", name, std::strerror(errno)));
      }
    }
    struct stat sb {};
    if (::fstat(fd, &sb) != 0) throw std::runtime_error(fmt::format("{}: cannot stat", name));
    j->eof = static_cast<haddr_t>(sb.st_size);
    j->device = sb.st_dev;
    j->inode = sb.st_ino;
    if (writable) {
      j->journal_fd = ::open(j->journal.c_str(), O_RDWR | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
      if (j->journal_fd < 0 || !begin_epoch(*j) || !sync_directory_of(j->journal)) {
        throw std::runtime_error(
            fmt::format("{}: cannot start the journal: {}", j->journal, std::strerror(errno)));
      }
    }
  } catch (const std::exception& e) {
    push_error(e.what());
    if (j->journal_fd >= 0) ::close(j->journal_fd);
    ::close(fd);
    delete j;
    return nullptr;
  }
  auto* file = new DriverFile{};
  file->j = j;
  return &file->pub;
}

herr_t driver_close(H5FD_t* f) {
  auto* file = reinterpret_cast<DriverFile*>(f);
  Journal* j = file->j;
  herr_t status = 0;
  if (j->journal_fd >= 0) {
    ::close(j->journal_fd);
    if (j->discard) {
      try {
        roll_back(j->fd, j->journal);
      } catch (const std::exception& e) {
        push_error(e.what());
        status = -1;
      }
    } else if (::fdatasync(j->fd) == 0) {
      // HDF5 has flushed and truncated: the file is complete, the journal no longer needed.
      ::unlink(j->journal.c_str());
    } else {
      status = -1;
    }
  }
  if (::close(j->fd) != 0) status = -1;
  delete j;
  delete file;
  return status;
}

int driver_cmp(const H5FD_t* a, const H5FD_t* b) {
  const Journal& x = journal_of(a);
  const Journal& y = journal_of(b);
  if (x.device != y.device) return x.device < y.device ? -1 : 1;
  if (x.inode != y.inode) return x.inode < y.inode ? -1 : 1;
  return 0;
}

herr_t driver_query(const H5FD_t*, unsigned long* flags) {
  if (flags) {
    *flags = H5FD_FEAT_AGGREGATE_METADATA | H5FD_FEAT_ACCUMULATE_METADATA | H5FD_FEAT_DATA_SIEVE |
             H5FD_FEAT_AGGREGATE_SMALLDATA | H5FD_FEAT_DEFAULT_VFD_COMPATIBLE;
  }
  return 0;
}

haddr_t driver_get_eoa(const H5FD_t* f, H5FD_mem_t) {
  return journal_of(f).eoa;
}

herr_t driver_set_eoa(H5FD_t* f, H5FD_mem_t, haddr_t addr) {
  journal_of(f).eoa = addr;
  return 0;
}

haddr_t driver_get_eof(const H5FD_t* f, H5FD_mem_t) {
  return journal_of(f).eof;
}

herr_t driver_get_handle(H5FD_t* f, hid_t, void** handle) {
  if (!handle) return -1;
  *handle = f;
  return 0;
}

herr_t driver_read(H5FD_t* f, H5FD_mem_t, hid_t, haddr_t addr, size_t size, void* buf) {
  if (addr == HADDR_UNDEF || addr + size > kMaxAddress) return -1;
  return pread_full(journal_of(f).fd, buf, size, static_cast<off_t>(addr)) ? 0 : -1;
}

herr_t driver_write(H5FD_t* f, H5FD_mem_t, hid_t, haddr_t addr, size_t size, const void* buf) {
  Journal& j = journal_of(f);
  if (addr == HADDR_UNDEF || addr + size > kMaxAddress || j.journal_fd < 0) return -1;
  // A failed write (a full disk, a file-size limit) is not reported to HDF5: a dataset or file
  // whose flush fails can then be neither closed nor freed, and HDF5 crashes on it at exit.
  // The failure is kept instead, the file is rolled back to its last commit when closed, and
  // every later write (all of them lost with the rollback) is dropped; commit() reports it.
  if (!j.write_error.empty() || j.discard) return 0;
  if (!save_pages(j, addr, addr + size)) {
    j.write_error = fmt::format("{}: journal write failed: {}", j.journal, std::strerror(errno));
    j.discard = true;
    return 0;
  }
  if (!faulty_pwrite(j.fd, buf, size, static_cast<off_t>(addr))) {
    j.write_error = fmt::format("{}: write failed: {}", j.path, std::strerror(errno));
    j.discard = true;
    return 0;
  }
  j.eof = std::max<haddr_t>(j.eof, addr + size);
  return 0;
}

herr_t driver_truncate(H5FD_t* f, hid_t, hbool_t) {
  Journal& j = journal_of(f);
  if (j.eoa == j.eof || j.discard || !j.write_error.empty()) return 0;
  if (j.eoa < j.eof && !save_pages(j, j.eoa, j.eof)) return -1;
  if (::ftruncate(j.fd, static_cast<off_t>(j.eoa)) != 0) return -1;
  j.eof = j.eoa;
  return 0;
}

H5FD_class_t make_class() {
  H5FD_class_t c{};
  c.name = "flocsim_journaled";
  c.maxaddr = kMaxAddress;
  c.fc_degree = H5F_CLOSE_SEMI;  // closing with objects still open is a bug: fail loudly
  c.open = driver_open;
  c.close = driver_close;
  c.cmp = driver_cmp;
  c.query = driver_query;
  c.get_eoa = driver_get_eoa;
  c.set_eoa = driver_set_eoa;
  c.get_eof = driver_get_eof;
  c.get_handle = driver_get_handle;
  c.read = driver_read;
  c.write = driver_write;
  c.truncate = driver_truncate;
  const H5FD_mem_t free_list_map[H5FD_MEM_NTYPES] = H5FD_FLMAP_DICHOTOMY;  // as the sec2 driver
  std::copy(std::begin(free_list_map), std::end(free_list_map), std::begin(c.fl_map));
  return c;
}

hid_t driver_id() {
  static const H5FD_class_t cls = make_class();
  static hid_t id = -1;
  if (id < 0 || H5Iis_valid(id) <= 0) id = H5FDregister(&cls);
  return id;
}

}  // namespace

std::string journal_path(const std::string& path) {
  return path + ".journal";
}

hid_t access_plist() {
  const hid_t id = driver_id();
  if (id < 0) throw std::runtime_error("cannot register the journaled HDF5 file driver");
  const hid_t fapl = H5Pcreate(H5P_FILE_ACCESS);
  if (fapl < 0 || H5Pset_driver(fapl, id, nullptr) < 0) {
    if (fapl >= 0) H5Pclose(fapl);
    throw std::runtime_error("cannot select the journaled HDF5 file driver");
  }
  return fapl;
}

namespace {

Journal& writable_journal(hid_t file, const char* what) {
  void* handle = nullptr;
  if (H5Fget_vfd_handle(file, H5P_FILE_ACCESS_DEFAULT, &handle) < 0 || !handle) {
    throw std::runtime_error(fmt::format("{}: not an open HDF5 file", what));
  }
  const hid_t fapl = H5Fget_access_plist(file);
  const hid_t driver = fapl >= 0 ? H5Pget_driver(fapl) : -1;
  if (fapl >= 0) H5Pclose(fapl);
  if (driver != driver_id()) {
    throw std::runtime_error(fmt::format("{}: file not opened with the journal", what));
  }
  Journal& j = journal_of(static_cast<H5FD_t*>(handle));
  if (j.journal_fd < 0) throw std::runtime_error(fmt::format("{}: file opened read-only", what));
  return j;
}

}  // namespace

void commit(hid_t file) {
  Journal& j = writable_journal(file, "commit");
  if (!j.write_error.empty()) throw std::runtime_error(j.write_error);
  if (!begin_epoch(j)) {
    throw std::runtime_error(fmt::format("{}: commit failed: {}", j.path, std::strerror(errno)));
  }
}

void discard_on_close(hid_t file) {
  writable_journal(file, "discard_on_close").discard = true;
}

std::string write_error(hid_t file) {
  return writable_journal(file, "write_error").write_error;
}

void recover(const std::string& path) {
  const std::string journal = journal_path(path);
  if (::access(journal.c_str(), F_OK) != 0) return;
  const int fd = ::open(path.c_str(), O_RDWR | O_CLOEXEC);
  if (fd < 0) {
    throw std::runtime_error(fmt::format("{}: cannot open to roll back from {}: {}", path, journal,
                                         std::strerror(errno)));
  }
  if (!lock(fd, LOCK_EX)) {
    ::close(fd);
    throw std::runtime_error(path + ": a running process has it open for writing");
  }
  try {
    roll_back(fd, journal);
  } catch (...) {
    ::close(fd);
    throw;
  }
  ::close(fd);
}

void fail_at_write(long n) {
  writes_until_failure = n;
}

void kill_at_write(long n) {
  writes_until_kill = n;
}

}  // namespace flocsim::journaled_file
