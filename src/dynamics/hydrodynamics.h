// Drag on an isolated prolate spheroid in simple shear (DESIGN §4.2; paper Sec. 2).
//
// Each segment is approximated by a spheroid of semi-axes a = l, c = l/r_e, r_e = 0.7 r_p/N_seg.
// With e = sqrt(1 - 1/r_e^2), Lg = ln((1+e)/(1-e)) (Kim & Karrila 1991, ch. 3):
//   XA = (8/3) e^3 / (-2e + (1+e^2) Lg)        YA = (16/3) e^3 / (2e + (3e^2-1) Lg)
//   XC = (4/3) e^3 (1-e^2) / (2e - (1-e^2) Lg) YC = (4/3) e^3 (2-e^2) / (-2e + (1+e^2) Lg)
//   YH = (4/3) e^5 / (-2e + (1+e^2) Lg)
//   F_hyd = 6 pi a [XA pp + YA (I-pp)] (U_inf(r) - v)
//   T_hyd = 8 pi a^3 { [XC pp + YC (I-pp)] (Omega_inf - w) + YH p x (E_inf p) }
// Simple shear U_inf = (z, 0, 0), Omega_inf = (0, 1/2, 0), E_inf,xz = E_inf,zx = 1/2
// (units: gammadot = 1, eta0 = 1, b = 1).
#pragma once

#include "model/params.h"
#include "model/state.h"

namespace flocsim {

inline Vec3 shear_velocity(const Vec3& r) { return Vec3(r.z(), 0.0, 0.0); }
inline Vec3 shear_vorticity() { return Vec3(0.0, 0.5, 0.0); }
// E_inf p for simple shear.
inline Vec3 shear_strain_rate_times(const Vec3& p) { return Vec3(0.5 * p.z(), 0.0, 0.5 * p.x()); }

// Transversely isotropic tensor alpha pp + beta (I - pp).
inline Mat3 axial_tensor(const Vec3& p, double alpha, double beta) {
  return beta * Mat3::Identity() + (alpha - beta) * p * p.transpose();
}

// Resistance and mobility of one segment with axis p. Mobility = inverse resistance.
struct SegmentMobility {
  Mat3 A_inv;  // translational mobility [1/(eta0 b)]
  Mat3 C_inv;  // rotational mobility [1/(eta0 b^3)]
};

Mat3 translational_resistance(const Params& P, const Vec3& p);  // A
Mat3 rotational_resistance(const Params& P, const Vec3& p);     // C
// H : E_inf, the torque that the strain part of the flow exerts on a segment held still.
Vec3 strain_torque(const Params& P, const Vec3& p);
SegmentMobility segment_mobility(const Params& P, const Vec3& p);

// Velocity of a force- and torque-free segment: (U_inf(r), Omega_inf + C^-1 H:E_inf).
// Angular part reduces to Jeffery's Omega + (YH/YC) p x (E p).
Vec6 free_segment_velocity(const Params& P, const Vec3& r, const Vec3& p);

// Hydrodynamic force and torque on a segment moving with (v, w): the resistance form above.
Vec6 hydrodynamic_load(const Params& P, const Vec3& r, const Vec3& p, const Vec6& velocity);

// Jeffery's tumbling period 2 pi (r_e + 1/r_e) / gammadot.
inline double jeffery_period(double r_e) { return 2.0 * M_PI * (r_e + 1.0 / r_e); }

}  // namespace flocsim
