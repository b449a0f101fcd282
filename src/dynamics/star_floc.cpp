#include "dynamics/star_floc.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <vector>

#include <Eigen/Dense>
#include <fmt/format.h>

#include "dynamics/initial_configuration.h"
#include "dynamics/segment_distance.h"

namespace flocsim {

namespace {

constexpr int kCrossings = kStarFibers - 1;  // per fiber
constexpr double kGapTolerance = 1e-9;       // [b]

struct StarLine {
  Vec3 normal, direction, foot;  // n_k, t_k, c + d n_k
  // Crossings along the fiber by increasing s: the other fiber, s [b], +1 over / -1 under.
  std::array<int, kCrossings> other{};
  std::array<double, kCrossings> s{};
  std::array<int, kCrossings> over{};
};

std::array<StarLine, kStarFibers> star_lines(const Vec3& centre, double d) {
  std::array<StarLine, kStarFibers> lines;
  for (int k = 0; k < kStarFibers; ++k) {
    const double a = 0.5 * M_PI + 2.0 * M_PI * k / kStarFibers;
    lines[k].normal = Vec3(std::cos(a), 0.0, std::sin(a));
    lines[k].direction = Vec3(-std::sin(a), 0.0, std::cos(a));
    lines[k].foot = centre + d * lines[k].normal;
  }
  for (int k = 0; k < kStarFibers; ++k) {
    std::vector<std::pair<double, int>> crossing;
    for (int j = 0; j < kStarFibers; ++j) {
      if (j == k) continue;
      // (foot_k + s t_k - c) . n_j = d
      const double s = d * (1.0 - lines[k].normal.dot(lines[j].normal)) /
                       lines[k].direction.dot(lines[j].normal);
      crossing.emplace_back(s, j);
    }
    std::sort(crossing.begin(), crossing.end());
    for (int c = 0; c < kCrossings; ++c) {
      lines[k].s[c] = crossing[c].first;
      lines[k].other[c] = crossing[c].second;
      lines[k].over[c] = c % 2 == 0 ? 1 : -1;
    }
  }
  // The alternation must be consistent: k over j at their crossing iff j under k.
  for (int k = 0; k < kStarFibers; ++k)
    for (int c = 0; c < kCrossings; ++c) {
      const StarLine& o = lines[lines[k].other[c]];
      const int back = static_cast<int>(std::find(o.other.begin(), o.other.end(), k) - o.other.begin());
      if (o.over[back] != -lines[k].over[c])
        throw std::logic_error("star_floc: the alternating over/under assignment is inconsistent");
    }
  return lines;
}

// Heights Y_0..Y_N of one fiber's ends and joints, and their s positions, for the crossing
// heights `target` (by crossing, in the line's order): least discrete bending, iterated with the
// projection of the segments. Gives the segments' slopes and the first end's height Y_0; false if
// the heights cannot be met.
bool fiber_profile(const Params& P, const StarLine& line, const std::array<double, kCrossings>& target,
                   std::vector<double>& slope, double& first_height) {
  const int N = P.N_seg;
  const double l = P.l;
  std::vector<double> S(N + 1);
  for (int m = 0; m <= N; ++m) S[m] = -0.5 * P.L + 2.0 * l * m;
  slope.assign(N, 0.0);
  const int unknowns = N + 1, rows = kCrossings;
  for (int iteration = 0; iteration < 50; ++iteration) {
    Eigen::MatrixXd D = Eigen::MatrixXd::Zero(std::max(N - 1, 1), unknowns);
    for (int m = 1; m < N; ++m) {
      D(m - 1, m - 1) = 1.0;
      D(m - 1, m) = -2.0;
      D(m - 1, m + 1) = 1.0;
    }
    Eigen::MatrixXd C = Eigen::MatrixXd::Zero(rows, unknowns);
    for (int c = 0; c < rows; ++c) {
      const double s = line.s[c];
      if (s <= S[0] || s >= S[N]) return false;  // the crossing is off the fiber
      int a = 0;
      while (a + 1 < N && S[a + 1] <= s) ++a;
      const double w = (s - S[a]) / (S[a + 1] - S[a]);
      C(c, a) = 1.0 - w;
      C(c, a + 1) = w;
    }
    Eigen::MatrixXd K = Eigen::MatrixXd::Zero(unknowns + rows, unknowns + rows);
    K.topLeftCorner(unknowns, unknowns) = 2.0 * D.transpose() * D;
    K.topRightCorner(unknowns, rows) = C.transpose();
    K.bottomLeftCorner(rows, unknowns) = C;
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(unknowns + rows);
    for (int c = 0; c < rows; ++c) rhs(unknowns + c) = target[c];
    const Eigen::FullPivLU<Eigen::MatrixXd> lu(K);
    if (lu.rank() < unknowns + rows) return false;
    const Eigen::VectorXd x = lu.solve(rhs);
    const Eigen::VectorXd Y = x.head(unknowns);
    if (!((C * Y - rhs.tail(rows)).cwiseAbs().maxCoeff() <= 1e-9)) return false;
    first_height = Y(0);
    double moved = 0.0;
    std::vector<double> S_next(N + 1, 0.0);
    for (int m = 0; m < N; ++m) {
      const double rise = (Y(m + 1) - Y(m)) / (2.0 * l);
      if (!(std::abs(rise) < 0.5)) return false;  // steeper than 30 degrees: not a weave
      slope[m] = std::asin(rise);
      S_next[m + 1] = S_next[m] + 2.0 * l * std::cos(slope[m]);
    }
    const double mid = 0.5 * (S_next[0] + S_next[N]);
    for (int m = 0; m <= N; ++m) {
      S_next[m] -= mid;
      moved = std::max(moved, std::abs(S_next[m] - S[m]));
    }
    S = S_next;
    if (moved < 1e-12 * P.L) break;
  }
  return true;
}

// Fiber k built from its segment slopes: the chain runs from its first end, at height
// `first_height`, placed so that the fiber's projection is centred on the line's foot.
void append_fiber(const Params& P, const StarLine& line, const std::vector<double>& slope,
                  double first_height, State& s) {
  const Vec3 up = Vec3::UnitY();
  const Vec3 e2 = line.direction.cross(up);
  Mat3 base;
  base.col(0) = up;
  base.col(1) = e2;
  base.col(2) = line.direction;
  const Quat q_base(base);
  double projected = 0.0;
  for (double beta : slope) projected += 2.0 * P.l * std::cos(beta);
  Vec3 joint = line.foot - 0.5 * projected * line.direction + first_height * up;
  for (double beta : slope) {
    const Quat q = (Quat(Eigen::AngleAxisd(beta, e2)) * q_base).normalized();
    const Vec3 p = axis(q);
    s.r.push_back(joint + P.l * p);
    s.q.push_back(q);
    joint += 2.0 * P.l * p;
  }
}

State build(const Params& P, const std::array<StarLine, kStarFibers>& lines,
            const std::array<std::array<double, kCrossings>, kStarFibers>& target, bool& ok) {
  State s;
  s.segments_per_fiber = P.N_seg;
  ok = true;
  for (int k = 0; k < kStarFibers; ++k) {
    std::vector<double> slope;
    double first_height = 0.0;
    if (!fiber_profile(P, lines[k], target[k], slope, first_height)) {
      ok = false;
      return s;
    }
    append_fiber(P, lines[k], slope, first_height, s);
  }
  return s;
}

// Smallest surface gap between fibers a and b, over their segment pairs [b].
double fiber_gap(const Params& P, const State& s, int a, int b) {
  double gap = INFINITY;
  for (int i = s.first_segment(a); i < s.first_segment(a) + P.N_seg; ++i)
    for (int j = s.first_segment(b); j < s.first_segment(b) + P.N_seg; ++j)
      gap = std::min(gap, spherocylinder_contact(s.r[i], axis(s.q[i]), P.l, s.r[j],
                                                 axis(s.q[j]), P.l)
                              .gap);
  return gap;
}

}  // namespace

double star_radius(const Params& P, const State& star) {
  Vec3 centre = Vec3::Zero();
  for (const Vec3& r : star.r) centre += r;
  centre /= star.segments();
  double radius = 0.0;
  for (int i = 0; i < star.segments(); ++i) {
    const Vec3 p = axis(star.q[i]);
    for (double end : {-P.l, P.l})
      radius = std::max(radius, (star.r[i] + end * p - centre).norm() + 1.0);
  }
  return radius;
}

State star_floc(const Params& P, const StarSpec& spec) {
  if (P.N_fib != kStarFibers)
    throw ConfigurationError(fmt::format("the star has {} fibers, the run {}", kStarFibers, P.N_fib));
  if (P.N_seg < 3)
    throw ConfigurationError(fmt::format(
        "fiber.segments = {}: a fiber must bend at two joints or more to pass over and under "
        "four others; allowed: fiber.segments >= 3",
        P.N_seg));
  const double d = spec.offset * P.L;
  // The tips (outer crossings) at s = +-d tan 72 deg must lie half a segment or more inside the
  // fiber's ends, and the inner crossings (+-d tan 36) at least two diameters (4 b) apart.
  const double most = (0.5 * P.L - P.l) / std::tan(0.4 * M_PI) / P.L;
  const double least = 2.0 / std::tan(0.2 * M_PI) / P.L;
  if (!(spec.offset >= least && spec.offset <= most))
    throw ConfigurationError(fmt::format(
        "initial.star_offset = {}: the crossings must lie on the fibers, the outer ones half a "
        "segment or more from the ends; allowed: a number in [{:.4g}, {:.4g}] (units of L, for "
        "fiber.segments = {} and fiber.aspect_ratio = {})",
        spec.offset, least, most, P.N_seg, P.spec.aspect_ratio));
  const Vec3 centre = Vec3::Constant(0.5 * P.box_side);
  const std::array<StarLine, kStarFibers> lines = star_lines(centre, d);

  std::array<std::array<double, kCrossings>, kStarFibers> target{};
  for (int k = 0; k < kStarFibers; ++k)
    for (int c = 0; c < kCrossings; ++c) target[k][c] = lines[k].over[c] * (1.0 + 0.5 * spec.gap);
  State s;
  double worst = INFINITY;
  for (int iteration = 0; iteration < 100; ++iteration) {
    bool ok = false;
    s = build(P, lines, target, ok);
    if (!ok)
      throw ConfigurationError(fmt::format(
          "initial.star_offset = {}, fiber.segments = {}: the fibers cannot pass over and under "
          "their crossings (a segment would hold two crossings of opposite sides, or rise "
          "steeper than 30 deg); allowed: a larger star_offset or more segments",
          spec.offset, P.N_seg));
    // Each crossing's gap, corrected by moving both fibers apart (or together) along y.
    worst = 0.0;
    for (int k = 0; k < kStarFibers; ++k)
      for (int c = 0; c < kCrossings; ++c) {
        const int j = lines[k].other[c];
        if (j < k) continue;
        const double error = spec.gap - fiber_gap(P, s, k, j);
        worst = std::max(worst, std::abs(error));
        const int back = static_cast<int>(
            std::find(lines[j].other.begin(), lines[j].other.end(), k) - lines[j].other.begin());
        target[k][c] += 0.5 * error * lines[k].over[c];
        target[j][back] += 0.5 * error * lines[j].over[back];
      }
    if (worst <= kGapTolerance) break;
  }
  if (!(worst <= kGapTolerance))
    throw ConfigurationError(fmt::format(
        "initial.star_gap = {}: the crossing gaps did not converge to it (off by {:.3g} b); "
        "allowed: a gap in [0, contact.range) with a star_offset of about 0.1",
        spec.gap, worst));
  // Every pair of lines crosses once, so fibers meet only at their crossing (check_configuration
  // and the tests see no overlap elsewhere); the box must hold the star apart from its images.
  const double radius = star_radius(P, s);
  if (!(P.box_side > 2.0 * radius + P.h_c))
    throw ConfigurationError(fmt::format(
        "suspension.box = {}: the star (radius {:.4g} b) would meet its periodic images; "
        "allowed: suspension.box > {:.4g} (box side > 2 x radius + h_c)",
        P.spec.box, radius, (2.0 * radius + P.h_c) / P.L));
  return s;
}

}  // namespace flocsim
