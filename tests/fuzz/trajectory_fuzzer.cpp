// libFuzzer harness for the trajectory reader (src/io/h5md.*): any file is read whole (every
// frame, series, checkpoint and analysis) or refused with a TrajectoryError. A crash, a sanitizer
// report, a hang or another exception is a finding. Built with -DFLOCSIM_FUZZ=ON
// (scripts/fuzz.sh); the seeds in corpus/trajectory are small runs.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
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
