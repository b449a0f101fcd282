#include "dynamics/hydrodynamics.h"

namespace flocsim {

Mat3 translational_resistance(const Params& P, const Vec3& p) {
  return 6.0 * M_PI * P.l * axial_tensor(p, P.res.XA, P.res.YA);
}

Mat3 rotational_resistance(const Params& P, const Vec3& p) {
  return 8.0 * M_PI * P.l * P.l * P.l * axial_tensor(p, P.res.XC, P.res.YC);
}

Vec3 strain_torque(const Params& P, const Vec3& p) {
  return 8.0 * M_PI * P.l * P.l * P.l * P.res.YH * p.cross(shear_strain_rate_times(p));
}

SegmentMobility segment_mobility(const Params& P, const Vec3& p) {
  const double a = P.l;
  return {axial_tensor(p, 1.0 / P.res.XA, 1.0 / P.res.YA) / (6.0 * M_PI * a),
          axial_tensor(p, 1.0 / P.res.XC, 1.0 / P.res.YC) / (8.0 * M_PI * a * a * a)};
}

Vec6 free_segment_velocity(const Params& P, const Vec3& r, const Vec3& p) {
  Vec6 V;
  V.head<3>() = shear_velocity(r);
  // p x (E p) is perpendicular to p, where C^-1 = 1/(8 pi a^3 YC).
  V.tail<3>() = shear_vorticity() + (P.res.YH / P.res.YC) * p.cross(shear_strain_rate_times(p));
  return P.spec.shear_rate * V;
}

Vec6 hydrodynamic_load(const Params& P, const Vec3& r, const Vec3& p, const Vec6& velocity) {
  const double g = P.spec.shear_rate;
  Vec6 load;
  load.head<3>() = translational_resistance(P, p) * (g * shear_velocity(r) - velocity.head<3>());
  load.tail<3>() = rotational_resistance(P, p) * (g * shear_vorticity() - velocity.tail<3>()) +
                   g * strain_torque(P, p);
  return load;
}

}  // namespace flocsim
