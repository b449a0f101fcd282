#include "metrics/orientation.h"

#include <stdexcept>

namespace flocsim {

Mat3 orientation_tensor(std::span<const Quat> q) {
  if (q.empty()) throw std::invalid_argument("orientation tensor: no segments");
  Mat3 pp = Mat3::Zero();
  for (const Quat& qi : q) {
    const Vec3 p = axis(qi);
    pp.noalias() += p * p.transpose();
  }
  return pp / static_cast<double>(q.size());
}

Mat3 orientation_tensor(const State& s) { return orientation_tensor(std::span<const Quat>(s.q)); }

}  // namespace flocsim
