// Proxy lines are the silhouette's rectangle grown by their half-pixel margin, and are refused for
// capsules that reach the eye plane. The coverage quadratics give the silhouette that a ray-to-axis
// distance gives, and the ray-hit forms the first hit that marching along the ray gives.
#include "render/proxy.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

namespace flocsim::render {
namespace {

constexpr int image_size = 512;

Eigen::Vector2d to_window(const Camera& camera, const Eigen::Vector3d& x) {
  const Eigen::Vector4d clip =
      camera.projection.cast<double>() * camera.view.cast<double>() * x.homogeneous();
  return {0.5 * (clip.x() / clip.w() + 1.0) * image_size,
          0.5 * (clip.y() / clip.w() + 1.0) * image_size};
}

// Position of window point q in the line's frame: along its axis from `start`, across from it.
Eigen::Vector2d in_line_frame(const ProxyLine& line, const Eigen::Vector2d& q) {
  const Eigen::Vector2d start = line.start.cast<double>(), end = line.end.cast<double>();
  const Eigen::Vector2d u = (end - start).normalized();
  return {(q - start).dot(u), (q - start).dot(Eigen::Vector2d(-u.y(), u.x()))};
}

// The circle along which the rays (from the eye, or parallel to `forward`) graze the sphere of
// radius r about c: its picture is the sphere's outline.
std::vector<Eigen::Vector3d> outline(const Camera& camera, const Eigen::Vector3d& c, double r) {
  Eigen::Vector3d axis = camera.forward.cast<double>().normalized(), middle = c;
  double radius = r;
  if (!camera.orthographic) {
    const Eigen::Vector3d to_c = c - camera.eye.cast<double>();
    const double k = 1.0 - r * r / to_c.squaredNorm();
    axis = to_c.normalized();
    middle = camera.eye.cast<double>() + k * to_c;
    radius = r * std::sqrt(k);
  }
  const Eigen::Vector3d e1 = axis.unitOrthogonal(), e2 = axis.cross(e1);
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i < 720; ++i) {
    const double phi = 2.0 * std::numbers::pi * i / 720;
    points.push_back(middle + radius * (std::cos(phi) * e1 + std::sin(phi) * e2));
  }
  return points;
}

// Random capsules (half-length 15, radius 1..3) in a box of side 225, seen by every view. Random
// points on each capsule's surface and the outlines of its end spheres (the silhouette is the
// hull of those), projected, must lie inside its line with the margin of 1/2 px left (less
// 1e-3 px of rounding), and the line must be the smallest such rectangle: no longer or wider
// than the outlines' extent plus the two margins of 0.51 px and 1e-3 px (what 720 points on a
// circle fall short of its extent by, at most 1e-5 of its radius).
TEST(ProxyLine, IsTheSilhouettesRectangleWithTheMargin) {
  const Eigen::Vector3d edges = Eigen::Vector3d::Constant(225);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::normal_distribution<double> normal;
  auto random_unit = [&] {
    return Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized();
  };
  for (const View view : {View::iso, View::flow_gradient, View::flow_vorticity}) {
    const Camera camera = fit_camera(
        view, edges,
        Eigen::AlignedBox3f(Eigen::Vector3f::Constant(-10), Eigen::Vector3f::Constant(235)),
        image_size, image_size);
    const WindowRays rays = window_rays(camera, image_size, image_size);
    int checked = 0;
    for (int n = 0; n < 200; ++n) {
      const Eigen::Vector3d centre(225 * uniform(rng), 225 * uniform(rng), 225 * uniform(rng));
      const Eigen::Vector3d p = random_unit();
      const double radius = 1.0 + 2.0 * uniform(rng);
      const Capsule capsule{(centre - 15.0 * p).cast<float>(), (centre + 15.0 * p).cast<float>(),
                            float(radius), Eigen::Vector3f::Ones(), false};
      const std::optional<ProxyLine> line =
          proxy_line(capsule, camera, rays, image_size, image_size);
      ASSERT_TRUE(line.has_value()) << "a capsule inside the box, far from the eye";
      const double length = (line->end - line->start).cast<double>().norm();
      std::vector<Eigen::Vector3d> points = outline(camera, capsule.a.cast<double>(), radius);
      const std::vector<Eigen::Vector3d> outline_b =
          outline(camera, capsule.b.cast<double>(), radius);
      points.insert(points.end(), outline_b.begin(), outline_b.end());
      const std::size_t outline_points = points.size();
      for (int k = 0; k < 400; ++k) {
        // Half the random points on the end spheres, half on the cylinder.
        const Eigen::Vector3d d = random_unit();
        if (k % 2 == 0) {
          points.push_back((k % 4 == 0 ? capsule.a : capsule.b).cast<double>() + radius * d);
        } else {
          const Eigen::Vector3d on_axis = centre + 15.0 * (2.0 * uniform(rng) - 1.0) * p;
          points.push_back(on_axis + radius * (d - d.dot(p) * p).normalized());
        }
      }
      double s_min = INFINITY, s_max = -INFINITY, t_min = INFINITY, t_max = -INFINITY;
      for (std::size_t i = 0; i < points.size(); ++i) {
        const Eigen::Vector2d st = in_line_frame(*line, to_window(camera, points[i]));
        EXPECT_GE(st.x(), 0.5 - 1e-3);
        EXPECT_LE(st.x(), length - 0.5 + 1e-3);
        EXPECT_LE(std::abs(st.y()), 0.5 * line->width - 0.5 + 1e-3);
        if (i >= outline_points) continue;
        s_min = std::min(s_min, st.x());
        s_max = std::max(s_max, st.x());
        t_min = std::min(t_min, st.y());
        t_max = std::max(t_max, st.y());
      }
      EXPECT_LE(line->width, t_max - t_min + 1.02 + 1e-3);
      EXPECT_LE(length, s_max - s_min + 1.02 + 1e-3);
      ++checked;
    }
    EXPECT_EQ(checked, 200);
  }
}

TEST(ProxyLine, RefusedWhereTheCapsuleReachesTheEyePlane) {
  const Eigen::Vector3d edges = Eigen::Vector3d::Constant(100);
  const Camera camera =
      fit_camera(View::iso, edges,
                 Eigen::AlignedBox3f(Eigen::Vector3f::Zero(), Eigen::Vector3f::Constant(100)),
                 image_size, image_size);
  ASSERT_FALSE(camera.orthographic);
  const Eigen::Vector3f across = camera.forward.unitOrthogonal();
  // Across the eye, in its plane: one end on each side.
  const Capsule through_eye{camera.eye - 20.0f * across, camera.eye + 20.0f * across, 1.0f,
                            Eigen::Vector3f::Ones(), false};
  const WindowRays rays = window_rays(camera, image_size, image_size);
  EXPECT_FALSE(proxy_line(through_eye, camera, rays, image_size, image_size).has_value());
  // The same capsule moved 50 along the view is an ordinary one.
  const Capsule ahead{through_eye.a + 50.0f * camera.forward,
                      through_eye.b + 50.0f * camera.forward, 1.0f, Eigen::Vector3f::Ones(), false};
  EXPECT_TRUE(proxy_line(ahead, camera, rays, image_size, image_size).has_value());
}

// Distance [b] between the ray through window position q and the segment [a, b], in double
// precision, from first principles: the nearest axis point by ternary search (d^2 is convex in
// the axis parameter).
double ray_to_axis(const Camera& camera, const WindowRays& rays, const Eigen::Vector2d& q,
                   const Capsule& c) {
  const Eigen::Vector3d far = rays.far_origin + q.x() * rays.far_dx + q.y() * rays.far_dy;
  const Eigen::Vector3d origin = camera.orthographic ? far : camera.eye.cast<double>();
  const Eigen::Vector3d direction = camera.orthographic ? camera.forward.cast<double>().normalized()
                                                        : (far - origin).normalized();
  auto distance = [&](double s) {
    const Eigen::Vector3d x = c.a.cast<double>() + s * (c.b - c.a).cast<double>() - origin;
    return (x - x.dot(direction) * direction).norm();
  };
  double lo = 0.0, hi = 1.0;
  for (int i = 0; i < 200; ++i) {
    const double m1 = lo + (hi - lo) / 3.0, m2 = hi - (hi - lo) / 3.0;
    if (distance(m1) < distance(m2))
      hi = m2;
    else
      lo = m1;
  }
  return distance(0.5 * (lo + hi));
}

// capsule.frag's covers_quadratic, in double precision from the float coefficients.
bool covered_by_quadratics(const CoverageQuadratics& k, const Eigen::Vector2d& q) {
  const Eigen::Vector2d d = q - k.origin.cast<double>();
  auto f = [&](int i) {
    const float* c = &k.coefficients[std::size_t(6 * i)];
    return c[0] + d.x() * (c[1] + d.x() * c[3] + d.y() * c[4]) + d.y() * (c[2] + d.y() * c[5]);
  };
  return f(0) >= 0 || f(1) >= 0 || (f(2) >= 0 && f(3) >= 0 && f(4) >= 0);
}

// The cameras of the coverage and hit tests: a 225 b cube in a picture of image_size^2.
Camera cube_camera(View view) {
  return fit_camera(view, Eigen::Vector3d::Constant(225),
                    Eigen::AlignedBox3f(Eigen::Vector3f::Zero(), Eigen::Vector3f::Constant(225)),
                    image_size, image_size);
}

// Random capsules of radius 2 b and length 30 b, centred in the 225 b cube: every tenth (from
// the second) nearly end-on to the camera, the fourth exactly (a box edge, orthographic), the
// third of zero length.
struct RandomCapsules {
  explicit RandomCapsules(std::uint64_t seed) : rng(seed) {}
  Capsule next(int n, const Camera& camera, Eigen::Vector3d& centre) {
    centre = Eigen::Vector3d(225 * uniform(rng), 225 * uniform(rng), 225 * uniform(rng));
    Eigen::Vector3d p = Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized();
    if (n % 10 == 1) p = (0.01 * p - camera.forward.cast<double>()).normalized();
    if (n == 3) p = camera.forward.cast<double>();
    const double half_length = n == 2 ? 0.0 : 15.0;
    return {(centre - half_length * p).cast<float>(), (centre + half_length * p).cast<float>(), 2.0f,
            Eigen::Vector3f::Ones(), false};
  }
  std::mt19937_64 rng;
  std::uniform_real_distribution<double> uniform{0.0, 1.0};
  std::normal_distribution<double> normal;
};

// Random capsules (some seen nearly end-on, one exactly, one of zero length) and random window
// points around each: wherever the ray passes farther than 1e-4 radii from the capsule's
// surface, the quadratics must say covered exactly when the distance is below the radius. Float
// coefficients put the boundary within about 1e-6 radii of the true one (the shader's own
// ray-casting is no closer), so 1e-4 leaves a factor of 100.
TEST(CoverageQuadratics, MatchTheRayToAxisDistance) {
  RandomCapsules random(11);
  std::uniform_real_distribution<double>& uniform = random.uniform;
  std::mt19937_64& rng = random.rng;
  for (const View view : {View::iso, View::flow_gradient}) {
    const Camera camera = cube_camera(view);
    const WindowRays rays = window_rays(camera, image_size, image_size);
    int covered = 0, uncovered = 0;
    for (int n = 0; n < 60; ++n) {
      Eigen::Vector3d centre;
      const Capsule capsule = random.next(n, camera, centre);
      const Eigen::Vector2d middle = to_window(camera, centre);
      const CoverageQuadratics k = coverage_quadratics(capsule, camera, rays, middle);
      for (int i = 0; i < 400; ++i) {
        const Eigen::Vector2d q = middle + Eigen::Vector2d(80.0 * (2.0 * uniform(rng) - 1.0),
                                                           80.0 * (2.0 * uniform(rng) - 1.0)) *
                                               (i % 2 == 0 ? 1.0 : 0.1);
        const double d = ray_to_axis(camera, rays, q, capsule);
        if (std::abs(d - 2.0) < 2e-4) continue;
        EXPECT_EQ(covered_by_quadratics(k, q), d < 2.0)
            << "view " << int(view) << ", capsule " << n << ", distance " << d;
        ++(d < 2.0 ? covered : uncovered);
      }
    }
    // Both answers were asked for often.
    EXPECT_GT(covered, 1000);
    EXPECT_GT(uncovered, 1000);
  }
}

// capsule.frag's first_hit_from_forms in double precision from the float coefficients: the ray
// parameter t of window_ray's origin + t direction through q.
double first_hit_from_forms(const CoverageQuadratics& k, const RayHitForms& h, const Capsule& c,
                            const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                            const Eigen::Vector2d& q) {
  const Eigen::Vector2d d = q - k.origin.cast<double>();
  auto coverage = [&](int i) {
    const float* e = &k.coefficients[std::size_t(6 * i)];
    return e[0] + d.x() * (e[1] + d.x() * e[3] + d.y() * e[4]) + d.y() * (e[2] + d.y() * e[5]);
  };
  const auto& f = h.coefficients;
  const Eigen::Vector3d a = c.a.cast<double>(), b = c.b.cast<double>(), ba = b - a;
  const double baba = ba.squaredNorm();
  const double axis_k2 = f[0] + d.x() * (f[1] + d.x() * f[3] + d.y() * f[4]) +
                         d.y() * (f[2] + d.y() * f[5]);
  const double axis_k1 = f[6] + d.x() * f[7] + d.y() * f[8];
  const double along = ba.dot(direction), ray_k2 = direction.squaredNorm();
  const bool tube = axis_k2 > 1e-7 * baba * ray_k2;
  const double t_tube = (-axis_k1 - std::sqrt(std::max(baba * coverage(2), 0.0))) / axis_k2;
  const double axial = f[9] + d.x() * f[10] + d.y() * f[11] + t_tube * along;
  const bool cap_a = tube ? axial <= 0.0 : along > 0.0;
  const double end = coverage(cap_a ? 0 : 1);
  const double end_k1 = (origin - (cap_a ? a : b)).dot(direction);
  const double t_end = (-end_k1 - std::sqrt(std::max(end, 0.0))) / ray_k2;
  return tube && axial > 0.0 && axial < baba ? t_tube : t_end;
}

// Distance [b] from x to the segment [a, b].
double to_segment(const Capsule& c, const Eigen::Vector3d& x) {
  const Eigen::Vector3d a = c.a.cast<double>(), ba = (c.b - c.a).cast<double>();
  const double s = ba.squaredNorm() > 0 ? std::clamp((x - a).dot(ba) / ba.squaredNorm(), 0.0, 1.0)
                                        : 0.0;
  return (x - a - s * ba).norm();
}

// Random capsules (some nearly end-on, one exactly, one of zero length) and window points
// around each, in both projections. Marching along the ray (the distance to the axis segment is
// convex along it: its minimum by ternary search, then the first crossing of the radius by
// bisection towards the viewer) gives the first hit independently. Where the ray passes within
// 0.98 radii of the axis, the forms' hit lies within 1e-3 b of it; float coefficients at
// distances of ~400 b from the eye leave ~1e-4 b, and the margin keeps grazing rays (whose hit
// moves fast with the discriminant) out. Where it misses by up to a radius, the forms give the
// ray's point nearest to the axis segment (the silhouette seen from that pixel centre): its
// distance from the axis within 1e-3 b of the least, and the point within 1e-2 b of the ternary
// search's, which finds it only to ~1e-3 b where the distance is flat.
TEST(RayHitForms, GiveTheFirstHitAndTheNearestPointOfAMiss) {
  RandomCapsules random(23);
  std::uniform_real_distribution<double>& uniform = random.uniform;
  std::mt19937_64& rng = random.rng;
  for (const View view : {View::iso, View::flow_gradient}) {
    const Camera camera = cube_camera(view);
    const WindowRays rays = window_rays(camera, image_size, image_size);
    int hits = 0, misses = 0;
    for (int n = 0; n < 60; ++n) {
      Eigen::Vector3d centre;
      const Capsule capsule = random.next(n, camera, centre);
      const Eigen::Vector2d middle = to_window(camera, centre);
      const CoverageQuadratics k = coverage_quadratics(capsule, camera, rays, middle);
      const RayHitForms h = ray_hit_forms(capsule, camera, rays, middle);
      for (int i = 0; i < 200; ++i) {
        const Eigen::Vector2d q =
            middle + Eigen::Vector2d(40.0 * (2.0 * uniform(rng) - 1.0), 40.0 * (2.0 * uniform(rng) - 1.0));
        const Eigen::Vector3d far = rays.far_origin + q.x() * rays.far_dx + q.y() * rays.far_dy;
        const Eigen::Vector3d origin = camera.orthographic ? far : camera.eye.cast<double>();
        const Eigen::Vector3d direction =
            camera.orthographic ? camera.forward.cast<double>().normalized() : far - origin;
        auto at = [&](double t) { return Eigen::Vector3d(origin + t * direction); };
        auto gap = [&](double t) { return to_segment(capsule, at(t)); };
        // The capsule's stretch of the ray, and the point nearest to the axis in it.
        const double t_centre = (centre - origin).dot(direction) / direction.squaredNorm();
        const double reach = 40.0 / direction.norm();
        double lo = t_centre - reach, hi = t_centre + reach;
        for (int j = 0; j < 200; ++j) {
          const double m1 = lo + (hi - lo) / 3.0, m2 = hi - (hi - lo) / 3.0;
          if (gap(m1) < gap(m2))
            hi = m2;
          else
            lo = m1;
        }
        const double t_nearest = 0.5 * (lo + hi), nearest = gap(t_nearest);
        const double t = first_hit_from_forms(k, h, capsule, origin, direction, q);
        if (nearest < 0.98 * 2.0) {
          double outside = t_centre - reach, inside = t_nearest;  // the viewer's side first
          for (int j = 0; j < 200; ++j) {
            const double m = 0.5 * (outside + inside);
            if (gap(m) > 2.0)
              outside = m;
            else
              inside = m;
          }
          EXPECT_LT((at(t) - at(inside)).norm(), 1e-3)
              << "view " << int(view) << ", capsule " << n << ", ray " << nearest << " from the axis";
          ++hits;
        } else if (nearest > 2.0 && nearest < 4.0) {
          EXPECT_LT(std::abs(gap(t) - nearest), 1e-3)
              << "view " << int(view) << ", capsule " << n << ", a miss by " << nearest - 2.0;
          // Seen end-on, the whole stretch along the axis is nearest; the forms take the end
          // that the ray meets first.
          if (n != 3) {
            EXPECT_LT((at(t) - at(t_nearest)).norm(), 1e-2) << "capsule " << n;
          }
          ++misses;
        }
      }
    }
    EXPECT_GT(hits, 300);
    EXPECT_GT(misses, 300);
  }
}

}  // namespace
}  // namespace flocsim::render
