#include "render/proxy.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace flocsim::render {
namespace {

// c0 + cx x + cy y + cxx x^2 + cxy x y + cyy y^2.
struct Quadratic {
  double c0 = 0, cx = 0, cy = 0, cxx = 0, cxy = 0, cyy = 0;
  Quadratic operator+(const Quadratic& q) const {
    return {c0 + q.c0, cx + q.cx, cy + q.cy, cxx + q.cxx, cxy + q.cxy, cyy + q.cyy};
  }
  Quadratic operator*(double k) const {
    return {k * c0, k * cx, k * cy, k * cxx, k * cxy, k * cyy};
  }
};

// v0 + x vx + y vy.
template <int n>
struct Affine {
  Eigen::Matrix<double, n, 1> v0, vx, vy;
};
using Affine3 = Affine<3>;

template <int n>
Quadratic dot(const Affine<n>& p, const Affine<n>& q) {
  return {p.v0.dot(q.v0), p.vx.dot(q.v0) + p.v0.dot(q.vx), p.vy.dot(q.v0) + p.v0.dot(q.vy),
          p.vx.dot(q.vx), p.vx.dot(q.vy) + p.vy.dot(q.vx), p.vy.dot(q.vy)};
}
Affine3 cross(const Eigen::Vector3d& c, const Affine3& p) {
  return {c.cross(p.v0), c.cross(p.vx), c.cross(p.vy)};
}
Affine3 cross(const Affine3& p, const Eigen::Vector3d& c) {
  return {p.v0.cross(c), p.vx.cross(c), p.vy.cross(c)};
}
Affine3 operator+(const Affine3& p, const Affine3& q) {
  return {p.v0 + q.v0, p.vx + q.vx, p.vy + q.vy};
}
Affine3 constant(const Eigen::Vector3d& c) {
  return {c, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
}
Affine<1> dot(const Affine3& p, const Eigen::Vector3d& c) {
  return {Eigen::Matrix<double, 1, 1>(p.v0.dot(c)), Eigen::Matrix<double, 1, 1>(p.vx.dot(c)),
          Eigen::Matrix<double, 1, 1>(p.vy.dot(c))};
}

}  // namespace

WindowRays window_rays(const Camera& camera, int width, int height) {
  const Eigen::Matrix4d inverse_view_projection =
      (camera.projection.cast<double>() * camera.view.cast<double>()).inverse();
  auto far_point = [&](double qx, double qy) {
    const Eigen::Vector4d h =
        inverse_view_projection *
        Eigen::Vector4d(2.0 * qx / width - 1.0, 2.0 * qy / height - 1.0, 1.0, 1.0);
    return Eigen::Vector3d(h.head<3>() / h.w());
  };
  const Eigen::Vector3d origin = far_point(0, 0);
  return {origin, far_point(1, 0) - origin, far_point(0, 1) - origin};
}

namespace {

// CoverageQuadratics in double precision: end_a, end_b, cylinder, axial_a, axial_b.
std::array<Quadratic, 5> silhouette_quadratics(const Capsule& capsule, const Camera& camera,
                                               const WindowRays& rays,
                                               const Eigen::Vector2d& origin) {
  const Eigen::Vector3d a = capsule.a.cast<double>(), b = capsule.b.cast<double>();
  const Eigen::Vector3d ba = b - a;
  const double r2 = double(capsule.radius) * double(capsule.radius);
  const Eigen::Vector3d far_at_origin =
      rays.far_origin + origin.x() * rays.far_dx + origin.y() * rays.far_dy;
  // The ray through origin + (x, y): O + t D, one of O and D constant.
  Affine3 direction, a_from_origin;  // D, a - O
  if (camera.orthographic) {
    const Eigen::Vector3d n = camera.forward.cast<double>().normalized();
    direction = {n, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
    a_from_origin = {a - far_at_origin, -rays.far_dx, -rays.far_dy};
  } else {
    const Eigen::Vector3d eye = camera.eye.cast<double>();
    direction = {far_at_origin - eye, rays.far_dx, rays.far_dy};
    a_from_origin = {a - eye, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  }
  // U = (a - O) x D and V = (b - a) x D; one factor of each product is constant.
  const Affine3 u =
      camera.orthographic ? cross(a_from_origin, direction.v0) : cross(a_from_origin.v0, direction);
  const Affine3 v = cross(ba, direction);
  const Quadratic dd = dot(direction, direction), uv = dot(u, v), vv = dot(v, v);
  const Quadratic end_a = dd * r2 + dot(u, u) * -1.0;
  const Affine3 u_b = u + v;
  const Quadratic end_b = dd * r2 + dot(u_b, u_b) * -1.0;
  // The gap between the ray and the axis line, times |V|: the triple product
  // (a - O) . (D x (b - a)), written with its constant factors together. A zero-length axis is its
  // spheres alone, and so, to 1e-6 of its length in the picture, is an axis along parallel rays,
  // where V = 0 would make the cylinder's quadratic vanish everywhere.
  Quadratic cylinder{-1.0, 0, 0, 0, 0, 0};
  const bool along_the_rays =
      camera.orthographic && ba.cross(direction.v0).squaredNorm() <= 1e-12 * ba.squaredNorm();
  if (ba.squaredNorm() > 0.0 && !along_the_rays) {
    const Affine<1> line_gap = camera.orthographic
                                   ? dot(a_from_origin, ba.cross(direction.v0) * -1.0)
                                   : dot(direction, ba.cross(a_from_origin.v0));
    cylinder = vv * r2 + dot(line_gap, line_gap) * -1.0;
  }
  const Quadratic axial_a = uv * -1.0, axial_b = uv + vv;
  return {end_a, end_b, cylinder, axial_a, axial_b};
}

}  // namespace

CoverageQuadratics coverage_quadratics(const Capsule& capsule, const Camera& camera,
                                       const WindowRays& rays, const Eigen::Vector2d& origin) {
  CoverageQuadratics result;
  result.origin = origin.cast<float>();
  std::size_t k = 0;
  for (const Quadratic& q : silhouette_quadratics(capsule, camera, rays, origin))
    for (const double c : {q.c0, q.cx, q.cy, q.cxx, q.cxy, q.cyy})
      result.coefficients[k++] = float(c);
  return result;
}

RayHitForms ray_hit_forms(const Capsule& capsule, const Camera& camera, const WindowRays& rays,
                          const Eigen::Vector2d& origin) {
  const Eigen::Vector3d a = capsule.a.cast<double>(), b = capsule.b.cast<double>();
  const Eigen::Vector3d ba = b - a;
  const Eigen::Vector3d far_at_origin =
      rays.far_origin + origin.x() * rays.far_dx + origin.y() * rays.far_dy;
  Affine3 direction, origin_from_a;  // D, O - a
  if (camera.orthographic) {
    const Eigen::Vector3d n = camera.forward.cast<double>().normalized();
    direction = constant(n);
    origin_from_a = {far_at_origin - a, rays.far_dx, rays.far_dy};
  } else {
    const Eigen::Vector3d eye = camera.eye.cast<double>();
    direction = {far_at_origin - eye, rays.far_dx, rays.far_dy};
    origin_from_a = constant(eye - a);
  }
  // One factor of each product below is constant, so each is at most quadratic.
  const Affine3 v = cross(ba, direction);
  const Quadratic axis_k2 = dot(v, v);
  const Quadratic axis_k1 = dot(cross(ba, origin_from_a), v);
  const Quadratic axial_at_origin = dot(origin_from_a, constant(ba));
  RayHitForms result;
  std::size_t k = 0;
  auto put = [&](const Quadratic& q, bool quadratic) {
    for (const double c : {q.c0, q.cx, q.cy}) result.coefficients[k++] = float(c);
    if (quadratic)
      for (const double c : {q.cxx, q.cxy, q.cyy}) result.coefficients[k++] = float(c);
  };
  put(axis_k2, true);
  put(axis_k1, false);
  put(axial_at_origin, false);
  return result;
}

std::optional<ProxyLine> proxy_line(const Capsule& capsule, const Camera& camera,
                                    const WindowRays& rays, int width, int height) {
  const Eigen::Vector3d a = capsule.a.cast<double>(), b = capsule.b.cast<double>();
  const double r = capsule.radius;
  if (!camera.orthographic) {
    // Both end spheres wholly in front of the eye, so that each one's picture is an ellipse.
    const Eigen::Vector3d forward = camera.forward.cast<double>().normalized();
    const Eigen::Vector3d eye = camera.eye.cast<double>();
    if (!((a - eye).dot(forward) > 1.5 * r && (b - eye).dot(forward) > 1.5 * r))
      return std::nullopt;
  }
  const Eigen::Matrix4d view_projection =
      camera.projection.cast<double>() * camera.view.cast<double>();
  const Eigen::Vector4d clip = view_projection * (0.5 * (a + b)).homogeneous();
  if (!(clip.w() > 0.0)) return std::nullopt;
  const Eigen::Vector2d origin((clip.x() / clip.w() + 1.0) * 0.5 * width,
                               (clip.y() / clip.w() + 1.0) * 0.5 * height);
  // The silhouette is the convex hull of the end spheres' pictures, the ellipses end_a >= 0 and
  // end_b >= 0: f(p) = c0 + g.p + p^T M p >= 0 with M negative definite is the ellipse
  // (p - m)^T (-M) (p - m) <= F about m = -M^-1 g / 2, F = f(m), whose extent along a unit
  // vector e is e.m +- sqrt(F e^T (-M)^-1 e).
  const std::array<Quadratic, 5> q = silhouette_quadratics(capsule, camera, rays, origin);
  Eigen::Vector2d centre[2];
  Eigen::Matrix2d spread[2];  // F (-M)^-1
  for (int k = 0; k < 2; ++k) {
    const Quadratic& f = q[std::size_t(k)];
    Eigen::Matrix2d m;
    m << f.cxx, 0.5 * f.cxy, 0.5 * f.cxy, f.cyy;
    if (!(m(0, 0) < 0.0 && m.determinant() > 0.0)) return std::nullopt;
    const Eigen::Vector2d g(f.cx, f.cy);
    centre[k] = -0.5 * m.inverse() * g;
    const double value = f.c0 + 0.5 * g.dot(centre[k]);
    if (!(value > 0.0)) return std::nullopt;
    spread[k] = value * (-m).inverse();
  }
  Eigen::Vector2d u = centre[1] - centre[0];
  u = u.norm() > 1.0e-9 ? Eigen::Vector2d(u.normalized()) : Eigen::Vector2d::UnitX();
  const Eigen::Vector2d v(-u.y(), u.x());
  double s_min = INFINITY, s_max = -INFINITY, t_min = INFINITY, t_max = -INFINITY;
  for (int k = 0; k < 2; ++k) {
    const double s_half = std::sqrt(u.dot(spread[k] * u)), t_half = std::sqrt(v.dot(spread[k] * v));
    s_min = std::min(s_min, u.dot(centre[k]) - s_half);
    s_max = std::max(s_max, u.dot(centre[k]) + s_half);
    t_min = std::min(t_min, v.dot(centre[k]) - t_half);
    t_max = std::max(t_max, v.dot(centre[k]) + t_half);
  }
  // Grown by half a pixel on every side: llvmpipe bins a line into 64 px tiles by the pixel
  // centres its rectangle covers, while a multisampled pixel is drawn where any sample (up to
  // 3/8 px from the centre) is covered, so a tighter line loses the rows of such pixels at tile
  // seams; and by 1/100 px for the float coefficients of the shader's coverage test.
  constexpr double margin = 0.51;  // [px]
  const Eigen::Vector2d centre_line = origin + 0.5 * (t_min + t_max) * v;
  ProxyLine line;
  line.start = (centre_line + (s_min - margin) * u).cast<float>();
  line.end = (centre_line + (s_max + margin) * u).cast<float>();
  line.width = float(t_max - t_min + 2.0 * margin);
  return line;
}

}  // namespace flocsim::render
