#include "model/params.h"

#include <cmath>
#include <limits>
#include <numbers>

#include <fmt/format.h>

namespace flocsim {

ResistanceFunctions spheroid_resistance(double r_e) {
  if (!(r_e > 1.0)) throw ParamError("r_e", fmt::format("{}", r_e), "must be > 1 (prolate)");
  const double e = std::sqrt(1.0 - 1.0 / (r_e * r_e));
  const double e2 = e * e, e3 = e2 * e, e5 = e3 * e2;
  if (e < 1e-2) {
    // Near-sphere: the closed forms lose digits to cancellation (their denominators are
    // O(e^3) differences of O(e) terms: 1e-9 relative at e = 5e-3, 4e-5 at e = 1e-4). Their
    // series to O(e^4), expanded from the closed forms below, is good to 1e-9 at e = 1e-2 (the
    // O(e^6) terms), where the closed forms are good to 1e-10. YH -> 0 like e^2, the others -> 1.
    // e^2 = (r_e - 1)(r_e + 1)/r_e^2 keeps every digit (r_e - 1 is exact), where
    // 1 - 1/r_e^2 keeps only those above 1e-16 / e^2.
    const double s2 = (r_e - 1.0) * (r_e + 1.0) / (r_e * r_e), s4 = s2 * s2;
    return {1.0 - 0.4 * s2 - (17.0 / 175.0) * s4, 1.0 - 0.3 * s2 - (57.0 / 700.0) * s4,
            1.0 - 1.2 * s2 + (27.0 / 175.0) * s4, 1.0 - 0.9 * s2 + (18.0 / 175.0) * s4,
            0.5 * s2 - 0.2 * s4};
  }
  const double Lg = std::log((1.0 + e) / (1.0 - e));
  ResistanceFunctions r{};
  r.XA = (8.0 / 3.0) * e3 / (-2.0 * e + (1.0 + e2) * Lg);
  r.YA = (16.0 / 3.0) * e3 / (2.0 * e + (3.0 * e2 - 1.0) * Lg);
  r.XC = (4.0 / 3.0) * e3 * (1.0 - e2) / (2.0 * e - (1.0 - e2) * Lg);
  r.YC = (4.0 / 3.0) * e3 * (2.0 - e2) / (-2.0 * e + (1.0 + e2) * Lg);
  r.YH = (4.0 / 3.0) * e5 / (-2.0 * e + (1.0 + e2) * Lg);
  return r;
}

namespace {

std::string str(double v) { return fmt::format("{}", v); }

void require(bool ok, const char* key, double value, const char* allowed) {
  if (!ok) throw ParamError(key, str(value), allowed);
}

}  // namespace

Params make_params(const ModelSpec& s) {
  require(s.segments >= 1 && s.segments <= 1000, "fiber.segments", s.segments,
          "an integer in [1, 1000]");
  require(std::isfinite(s.aspect_ratio) && s.aspect_ratio > 1.0, "fiber.aspect_ratio",
          s.aspect_ratio, "a number > 1");
  require(std::isfinite(s.stiffness) && s.stiffness >= 0.0, "fiber.stiffness", s.stiffness,
          "a number >= 0");
  require(std::isfinite(s.stiffness_hard) && s.stiffness_hard >= 0.0, "fiber.stiffness_hard",
          s.stiffness_hard, "a number >= 0 (0 = isotropic)");
  require(std::isfinite(s.twist_ratio) && s.twist_ratio >= 0.0, "fiber.twist_ratio",
          s.twist_ratio, "a number >= 0");
  require(std::isfinite(s.theta_eq) && std::abs(s.theta_eq) < M_PI, "fiber.theta_eq", s.theta_eq,
          "an angle in (-pi, pi) rad");
  require(std::isfinite(s.phi_eq) && std::abs(s.phi_eq) <= M_PI, "fiber.phi_eq", s.phi_eq,
          "an angle in [-pi, pi] rad");
  require(s.equivalent_aspect_ratio == 0.0 || s.equivalent_aspect_ratio > 1.0,
          "fiber.equivalent_aspect_ratio", s.equivalent_aspect_ratio,
          "0 (use 0.7 r_p / N_seg) or a number > 1");
  require(std::isfinite(s.concentration) && s.concentration >= 0.0,
          "suspension.concentration", s.concentration, "a number >= 0");
  require(std::isfinite(s.box) && s.box >= 1.0 && s.box <= 20.0, "suspension.box", s.box,
          "a number in [1, 20] (box side / L; the paper uses 1.5..4)");
  require(s.fibers >= 0, "suspension.fibers", s.fibers, "an integer >= 0 (0 = from concentration)");
  // inf: mu -> infinity, a contact never slides (friction.h); NaN fails the comparison.
  require(s.mu_stat >= 0.0, "contact.mu_stat", s.mu_stat, "a number >= 0, or inf (never slides)");
  require(std::isfinite(s.mu_kin) && s.mu_kin >= 0.0, "contact.mu_kin", s.mu_kin, "a number >= 0");
  require(std::isfinite(s.repulsion) && s.repulsion >= 0.0, "contact.repulsion", s.repulsion,
          "a number >= 0");
  require(std::isfinite(s.decay) && s.decay > 0.0, "contact.decay", s.decay, "a number > 0");
  require(std::isfinite(s.range) && s.range > 0.0 && s.range <= 2.0, "contact.range", s.range,
          "a number in (0, 2]");
  require(std::isfinite(s.attraction) && s.attraction >= 0.0, "contact.attraction",
          s.attraction, "a number >= 0");
  require(std::isfinite(s.attraction_decay) && s.attraction_decay > 0.0,
          "contact.attraction_decay", s.attraction_decay, "a number > 0");
  // Above 0.1 a first-order step cannot follow the flow; below kMinTimeStep, see params.h.
  require(std::isfinite(s.dt) && s.dt >= kMinTimeStep && s.dt <= 0.1, "run.dt", s.dt,
          "a number in [1e-8, 0.1] (strain units)");
  require(std::isfinite(s.strain) && s.strain >= 0.0, "run.strain", s.strain, "a number >= 0");
  if (!(s.strain / s.dt <= kMaxRunSteps))
    throw ParamError("run.strain", str(s.strain),
                     fmt::format("at most {:g} steps of run.dt = {}: a strain <= {:g}",
                                 kMaxRunSteps, s.dt, kMaxRunSteps * s.dt));
  require(std::isfinite(s.drift_beta) && s.drift_beta >= 0.0 && s.drift_beta <= 1.0,
          "run.drift_beta", s.drift_beta, "a number in [0, 1]");
  require(std::isfinite(s.max_approach) && s.max_approach >= 0.0 && s.max_approach <= 1.0,
          "run.max_approach", s.max_approach, "a number in [0, 1] (0: never substep)");

  require(s.shear_rate == 0.0 || s.shear_rate == 1.0, "run.flow", s.shear_rate,
          "\"shear\" (1) or \"quiescent\" (0)");

  Params p{};
  p.spec = s;
  p.N_seg = s.segments;
  p.l = s.aspect_ratio / s.segments;  // L = 2 l N_seg = r_p d, d = 2b
  p.L = 2.0 * p.l * p.N_seg;
  p.EI = s.stiffness * std::pow(p.L, 4);
  p.kappa_b = p.EI / (2.0 * p.l);
  p.kappa_hard = s.stiffness_hard > 0.0 ? s.stiffness_hard * std::pow(p.L, 4) / (2.0 * p.l)
                                        : p.kappa_b;
  p.kappa_t = s.twist_ratio * p.kappa_b;
  p.r_e = s.equivalent_aspect_ratio > 0.0 ? s.equivalent_aspect_ratio
                                          : 0.7 * s.aspect_ratio / s.segments;
  require(p.r_e > 1.0, "fiber.aspect_ratio", s.aspect_ratio,
          "large enough that r_e = 0.7 r_p / N_seg > 1");
  p.box_side = s.box * p.L;
  const double zeta3 = s.box * s.box * s.box;
  // Counted in double before the cast: a huge concentration must not wrap around an int.
  const double fibers = s.fibers > 0 ? s.fibers : std::round(s.concentration * zeta3);
  require(fibers >= 1.0, "suspension.concentration", s.concentration,
          "large enough that round(nL^3 zeta^3) >= 1 fiber");
  {
    // Fibers (cylinders of volume pi b^2 L) fill at most the whole box, nL^3 <= L^2/(pi b^2);
    // random placement gives up long before (DESIGN §4.9). And at most kMaxSegments segments.
    const double by_volume = std::floor(std::pow(p.box_side, 3) / (M_PI * p.L));
    const double by_segments = std::floor(kMaxSegments / p.N_seg);
    const double most = std::min(by_volume, by_segments);
    if (fibers > most) {
      const std::string why =
          by_volume <= by_segments
              ? std::string("fibers fill at most the box volume, pi b^2 L each")
              : fmt::format("at most {:g} segments in a box", kMaxSegments);
      if (s.fibers > 0)
        throw ParamError("suspension.fibers", std::to_string(s.fibers),
                         fmt::format("at most {:g} fibers in this box ({})", most, why));
      throw ParamError("suspension.concentration", str(s.concentration),
                       fmt::format("nL^3 at most {:.6g} in this box, {:g} fibers ({})",
                                   most / zeta3, most, why));
    }
  }
  p.N_fib = static_cast<int>(fibers);
  p.number_density = p.N_fib / std::pow(p.box_side, 3);
  p.F_rep = 6.0 * M_PI * p.l * s.repulsion;
  p.h_c = s.range;
  p.res = spheroid_resistance(p.r_e);
  return p;
}

double u_fiber_radius(double l, double theta_eq) {
  const double h = 0.5 * std::abs(theta_eq);
  if (h == 0.0) return std::numeric_limits<double>::infinity();
  return 0.5 * (l / std::sin(h) + l / std::tan(h));
}

double u_fiber_curvature(double l, double theta_eq) {
  return 2.0 / l * std::tan(0.25 * std::abs(theta_eq));
}

double theta_eq_for_curvature(double l, double b_over_R_U) {
  if (!(b_over_R_U >= 0.0 && b_over_R_U <= 2.0 / l))
    throw ParamError("b/R_U", fmt::format("{}", b_over_R_U),
                     fmt::format("needs 0 <= b/R_U <= 2/l = {:.6g} (theta_eq up to pi)", 2.0 / l));
  return 4.0 * std::atan(0.5 * l * b_over_R_U);
}

double crowding_factor(double nL3) { return std::numbers::pi / 6.0 * nL3; }

}  // namespace flocsim
