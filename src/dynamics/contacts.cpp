#include "dynamics/contacts.h"

#include <cmath>

namespace flocsim {

double normal_force(const Params& P, double h) {
  const ModelSpec& s = P.spec;
  return 6.0 * M_PI * P.l *
         (s.repulsion * std::exp(-s.decay * h) - s.attraction * std::exp(-s.attraction_decay * h * h));
}

double normal_stiffness(const Params& P, double h) {
  const ModelSpec& s = P.spec;
  return 6.0 * M_PI * P.l *
         (s.decay * s.repulsion * std::exp(-s.decay * h) -
          2.0 * s.attraction_decay * h * s.attraction * std::exp(-s.attraction_decay * h * h));
}

double repulsion_gap(const Params& P, double F_N) {
  const ModelSpec& s = P.spec;
  return std::log(6.0 * M_PI * P.l * s.repulsion / F_N) / s.decay;
}

}  // namespace flocsim
