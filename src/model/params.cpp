#include "model/params.h"

#include <algorithm>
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

std::string list_text(const std::vector<double>& v) {
  std::string out = "[";
  for (std::size_t i = 0; i < v.size(); ++i) out += (i ? ", " : "") + str(v[i]);
  return out + "]";
}

std::vector<double> as_doubles(const std::vector<int>& v) { return {v.begin(), v.end()}; }

// [classes]: one list of fractions, the others empty or of one value per class.
void check_classes(const ModelSpec& s) {
  const std::size_t n = s.class_fraction.size();
  const struct {
    const char* key;
    std::vector<double> values;
  } lists[] = {{"classes.segments", as_doubles(s.class_segments)},
               {"classes.stiffness", s.class_stiffness},
               {"classes.theta_eq", s.class_theta_eq},
               {"classes.phi_eq", s.class_phi_eq}};
  for (const auto& list : lists) {
    if (n == 0 && !list.values.empty())
      throw ParamError(list.key, list_text(list.values),
                       "a list only beside classes.fraction, which gives the classes");
    if (!list.values.empty() && list.values.size() != n)
      throw ParamError(list.key, list_text(list.values),
                       fmt::format("one value per class: {} values for the {} classes of "
                                   "classes.fraction (or an empty list: [fiber]'s value)",
                                   list.values.size(), n));
  }
  if (n == 0) return;
  if (n == 1)
    throw ParamError("classes.fraction", list_text(s.class_fraction),
                     "at least two classes (one class is [fiber] itself), or [] for none");
  double sum = 0.0;
  for (double f : s.class_fraction) {
    if (!(std::isfinite(f) && f > 0.0 && f <= 1.0))
      throw ParamError("classes.fraction", list_text(s.class_fraction),
                       "fractions in (0, 1] of N_fib that sum to 1");
    sum += f;
  }
  if (std::abs(sum - 1.0) > 1e-9)
    throw ParamError("classes.fraction", list_text(s.class_fraction),
                     fmt::format("fractions of N_fib that sum to 1 (these sum to {})", sum));
  for (int segments : s.class_segments)
    if (segments < 1 || segments > 1000)
      throw ParamError("classes.segments", list_text(as_doubles(s.class_segments)),
                       "segment counts (fiber lengths) in [1, 1000]");
  for (double x : s.class_stiffness)
    if (!(std::isfinite(x) && x >= 0.0))
      throw ParamError("classes.stiffness", list_text(s.class_stiffness), "numbers >= 0");
  for (double x : s.class_theta_eq)
    if (!(std::isfinite(x) && std::abs(x) < M_PI))
      throw ParamError("classes.theta_eq", list_text(s.class_theta_eq),
                       "angles in (-pi, pi) rad");
  for (double x : s.class_phi_eq)
    if (!(std::isfinite(x) && std::abs(x) <= M_PI))
      throw ParamError("classes.phi_eq", list_text(s.class_phi_eq), "angles in [-pi, pi] rad");
}

// The classes with their stiffnesses and shapes; p.L becomes the number-mean length
// sum_k fraction_k L_k, the length of nL^3 and of the box side zeta L.
void make_classes(const ModelSpec& s, Params& p) {
  const std::size_t n = std::max<std::size_t>(1, s.class_fraction.size());
  p.classes.clear();
  double mean_length = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    FiberClass c{};
    c.fraction = s.class_fraction.empty() ? 1.0 : s.class_fraction[k];
    c.N_seg = s.class_segments.empty() ? p.N_seg : s.class_segments[k];
    c.L = 2.0 * p.l * c.N_seg;
    c.EI = s.class_stiffness.empty() ? p.EI : s.class_stiffness[k] * std::pow(c.L, 4);
    c.stiffness = c.EI / std::pow(c.L, 4);
    c.kappa_b = c.EI / (2.0 * p.l);
    c.kappa_hard = p.kappa_b > 0.0 ? p.kappa_hard * (c.kappa_b / p.kappa_b) : p.kappa_hard;
    c.kappa_t = s.twist_ratio * c.kappa_b;
    c.theta_eq = s.class_theta_eq.empty() ? s.theta_eq : s.class_theta_eq[k];
    c.phi_eq = s.class_phi_eq.empty() ? s.phi_eq : s.class_phi_eq[k];
    mean_length += c.fraction * c.L;
    p.classes.push_back(c);
  }
  if (n > 1) p.L = mean_length;
}

// Fibers per class: round(fraction N_fib) by largest remainders (ties to the earlier class), so
// that the counts sum to N_fib and each is within one fiber of its share; classes in order.
void count_classes(Params& p) {
  std::vector<double> remainder(p.classes.size());
  int assigned = 0;
  for (std::size_t k = 0; k < p.classes.size(); ++k) {
    const double share = p.classes[k].fraction * p.N_fib;
    p.classes[k].count = static_cast<int>(std::floor(share));
    remainder[k] = share - p.classes[k].count;
    assigned += p.classes[k].count;
  }
  for (; assigned < p.N_fib; ++assigned) {
    const auto most = std::max_element(remainder.begin(), remainder.end());
    ++p.classes[static_cast<std::size_t>(most - remainder.begin())].count;
    *most = -1.0;
  }
  p.fiber_class.clear();
  int first = 0;
  for (std::size_t k = 0; k < p.classes.size(); ++k) {
    p.classes[k].first_fiber = first;
    first += p.classes[k].count;
    p.fiber_class.insert(p.fiber_class.end(), p.classes[k].count, static_cast<int>(k));
  }
}

}  // namespace

std::vector<int> Params::fiber_lengths() const {
  std::vector<int> n(static_cast<std::size_t>(N_fib));
  for (int f = 0; f < N_fib; ++f) n[f] = fiber(f).N_seg;
  return n;
}

double Params::longest_fiber() const {
  double longest = 0.0;
  for (const FiberClass& c : classes) longest = std::max(longest, c.L);
  return longest;
}

int Params::total_segments() const {
  int total = 0;
  for (const FiberClass& c : classes) total += c.count * c.N_seg;
  return total;
}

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

  check_classes(s);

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
  make_classes(s, p);  // sets p.L to the number-mean length of a polydisperse suspension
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
    int longest = 0;
    for (const FiberClass& c : p.classes) longest = std::max(longest, c.N_seg);
    const double by_segments = std::floor(kMaxSegments / longest);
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
  count_classes(p);
  p.number_density = p.N_fib / std::pow(p.box_side, 3);
  p.F_rep = 6.0 * M_PI * p.l * s.repulsion;
  p.h_c = s.range;
  // A segment reaching its own periodic image would need a contact of a segment with itself;
  // the contact search takes every other image (box.h, for_each_other_image).
  const double reach = 2.0 * p.l + 2.0 + p.h_c;
  if (!(p.box_side > reach))
    throw ParamError("suspension.box", str(s.box),
                     fmt::format("a box side zeta L above a segment's reach 2l + 2b + h_c = {:.6g} "
                                 "b (here zeta L = {:.6g} b), so that no segment meets its own "
                                 "image: zeta > {:.6g}",
                                 reach, p.box_side, reach / p.L));
  p.res = spheroid_resistance(p.r_e);
  return p;
}

std::string describe_fibers(const Params& P) {
  if (!P.polydisperse()) return fmt::format("{} fibers x {} segments", P.N_fib, P.N_seg);
  std::string classes;
  for (std::size_t k = 0; k < P.classes.size(); ++k)
    classes += fmt::format("{}{} x {}", k == 0 ? "" : k + 1 == P.classes.size() ? " and " : ", ",
                           P.classes[k].count, P.classes[k].N_seg);
  return fmt::format("{} fibers ({} segments)", P.N_fib, classes);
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
