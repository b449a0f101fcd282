// For tests/io/mdanalysis_check.py: what flocsim's own reader and Lees–Edwards box give for a
// trajectory, printed for another tool to compare with. Lines:
//   frames F segments N
//   position k i x y z      segment i of frame k [b]
//   pair k i j d            |minimum image| of r_j - r_i in frame k [b], for pairs that cross
//                           the sheared z face and whose distance the tilt changes
#include <cmath>
#include <cstdio>
#include <exception>

#include <fmt/format.h>

#include "io/h5md.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: le_pairs TRAJECTORY.h5\n");
    return 2;
  }
  try {
    const flocsim::TrajectoryReader reader = flocsim::TrajectoryReader::open(argv[1]);
    fmt::print("frames {} segments {}\n", reader.frames(), reader.segments());
    for (std::int64_t k = 0; k < reader.frames(); ++k) {
      const flocsim::Frame frame = reader.read_frame(k);
      const double side = frame.box.side;
      flocsim::LeesEdwardsBox untilted = frame.box;
      untilted.offset = 0.0;
      for (std::size_t i = 0; i < frame.r.size(); ++i)
        fmt::print("position {} {} {:.17g} {:.17g} {:.17g}\n", k, i, frame.r[i].x(),
                   frame.r[i].y(), frame.r[i].z());
      for (std::size_t i = 0; i < frame.r.size(); ++i)
        for (std::size_t j = i + 1; j < frame.r.size(); ++j) {
          int nz = 0;
          const double d = frame.box.minimum_image(frame.r[j] - frame.r[i], &nz).norm();
          const double d_untilted = untilted.minimum_image(frame.r[j] - frame.r[i]).norm();
          // Well inside half the box, the minimum image is unique whatever the tilt; a pair the
          // tilt moves by 5 % of the side tells a sheared box from a cubic one.
          if (nz != 0 && d < 0.3 * side && std::abs(d - d_untilted) > 0.05 * side)
            fmt::print("pair {} {} {} {:.17g}\n", k, i, j, d);
        }
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "le_pairs: %s\n", e.what());
    return 2;
  }
  return 0;
}
