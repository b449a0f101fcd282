// libFuzzer harness for the trajectory reader (src/io/h5md.*): any file is read whole (every
// frame, series, checkpoint and analysis) or refused with a TrajectoryError. A crash, a sanitizer
// report, a hang or another exception is a finding. Built with -DFLOCSIM_FUZZ=ON
// (scripts/fuzz.sh); the seeds in corpus/trajectory are small runs.
//
// Inputs whose global heap (the collections "GCOL" that hold variable-length strings) is not
// self-consistent are left out: libhdf5 1.10.8 copies a heap object by the size it declares
// without checking it against its collection, a memory error in the library that no reader
// can refuse beforehand (tests/fuzz/upstream/README.md).
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>

#include "io/h5md.h"

namespace {

// The reader takes a path: the input goes to a file of this process.
const std::string& input_path() {
  static const std::string path =
      (std::filesystem::temp_directory_path() / ("flocsim_fuzz_" + std::to_string(::getpid()) + ".h5"))
          .string();
  return path;
}

std::uint64_t little_endian(const std::uint8_t* p, int bytes) {
  std::uint64_t v = 0;
  for (int k = bytes - 1; k >= 0; --k) v = (v << 8) | p[k];
  return v;
}

// Every global heap collection of the file (HDF5 file format, "Global Heap": "GCOL", version,
// 3 reserved bytes, the collection's size; then objects of index 2, reference count 2, reserved
// 4 and size 8 bytes, each object's data padded to 8 bytes, index 0 the free space) holds its
// objects within its own size. Searched for by signature: a false match only leaves an input out.
bool global_heaps_are_consistent(const std::uint8_t* data, std::size_t size) {
  static constexpr std::uint8_t kSignature[4] = {'G', 'C', 'O', 'L'};
  for (std::size_t at = 0; at + 16 <= size; ++at) {
    if (std::memcmp(data + at, kSignature, 4) != 0) continue;
    const std::uint64_t collection = little_endian(data + at + 8, 8);
    if (collection < 16 || collection > size - at) return false;
    const std::uint64_t end = at + collection;
    for (std::uint64_t p = at + 16; p + 16 <= end;) {
      const std::uint64_t index = little_endian(data + p, 2);
      const std::uint64_t object = little_endian(data + p + 8, 8);
      if (object > end - p) return false;
      if (index == 0) break;  // the free space: the rest of the collection
      const std::uint64_t padded = (object + 7) / 8 * 8;
      if (padded > end - p - 16) return false;
      p += 16 + padded;
    }
  }
  return true;
}

void read_everything(const flocsim::TrajectoryReader& r) {
  for (std::int64_t k = 0; k < r.frames(); ++k) (void)r.read_state(k);
  (void)r.scene_text();
  (void)r.parameters();
  for (const std::string& name : r.observable_names()) (void)r.read_observable(name);
  (void)r.read_checkpoint();
  (void)r.read_analysis();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (!global_heaps_are_consistent(data, size)) return -1;  // -1: not kept in the corpus
  const std::string& path = input_path();
  if (std::FILE* f = std::fopen(path.c_str(), "wb")) {
    std::fwrite(data, 1, size, f);
    std::fclose(f);
  } else {
    return 0;
  }
  try {
    read_everything(flocsim::TrajectoryReader::open(path));
  } catch (const flocsim::TrajectoryError&) {
  }
  std::remove(path.c_str());
  return 0;
}
