// Proxy primitives for the capsule impostors: window-space rectangles that cover a capsule's
// silhouette, drawn as wide lines (one primitive each, where a quad's two triangles would make
// llvmpipe shade the blocks along their shared diagonal twice).
#pragma once

#include <Eigen/Core>
#include <array>
#include <optional>

#include "render/camera.h"
#include "render/scene.h"

namespace flocsim::render {

// The rays through the window: the far-plane point under window position q [px] is
// far_origin + q.x far_dx + q.y far_dy (affine in q for perspective and orthographic cameras).
struct WindowRays {
  Eigen::Vector3d far_origin, far_dx, far_dy;
};
WindowRays window_rays(const Camera& camera, int width, int height);

// The capsule's silhouette as five quadratics in the window position q [px], each
// f(q) = c0 + cx x + cy y + cxx x^2 + cxy x y + cyy y^2 with (x, y) = q - origin: the ray through
// q passes within the radius of the axis segment (capsule.frag's per-sample coverage) exactly
// where end_a >= 0 or end_b >= 0 or (cylinder >= 0 and axial_a >= 0 and axial_b >= 0). With
// squared distances d^2(s) = |U + s V|^2 / |D|^2 from the ray (origin O, direction D) to the axis
// point a + s (b - a), U = (a - O) x D and V = (b - a) x D:
//   end_a = r^2 |D|^2 - |U|^2 and end_b = r^2 |D|^2 - |U + V|^2 (the end spheres),
//   cylinder = r^2 |V|^2 - (D . ((b - a) x (a - O)))^2 (the infinite cylinder),
//   axial_a = -U.V and axial_b = U.V + V.V (the ray's nearest axis point lies between the ends).
// Coefficients in the order c0, cx, cy, cxx, cxy, cyy, per quadratic in that order.
struct CoverageQuadratics {
  Eigen::Vector2f origin = Eigen::Vector2f::Zero();  // [window px]
  std::array<float, 30> coefficients{};
};
CoverageQuadratics coverage_quadratics(const Capsule& capsule, const Camera& camera,
                                       const WindowRays& rays, const Eigen::Vector2d& origin);

// The first hit of the ray O + t D through window position q [px] (D unnormalised: far-plane point
// minus eye for perspective cameras, the unit view direction for orthographic ones) needs the
// infinite cylinder's equation axis_k2 t^2 + 2 axis_k1 t + k0 = 0 and the hit's axial
// coordinate. With ba = b - a and V = ba x D, as forms in (x, y) = q - origin that the renderer
// computes per capsule in double precision, so that capsule.frag solves for t without the
// cancellation of a float ray cast from the eye:
//   axis_k2 = |V|^2 (quadratic), axis_k1 = (ba x (O - a)) . V (affine), and
//   axial_at_origin = ba . (O - a) (affine): the hit's axial coordinate times |ba| is
//   axial_at_origin + t ba . D.
// The cylinder's discriminant is |ba|^2 times CoverageQuadratics' cylinder and an end sphere's is
// its end_a or end_b. Coefficients c0, cx, cy, cxx, cxy, cyy of axis_k2, then c0, cx, cy of
// axis_k1 and of axial_at_origin.
struct RayHitForms {
  std::array<float, 12> coefficients{};
};
RayHitForms ray_hit_forms(const Capsule& capsule, const Camera& camera, const WindowRays& rays,
                          const Eigen::Vector2d& origin);

// The rectangle of `width` [px] centred on the segment start -> end [window px, y up], so that
// the ends are its short sides. Contains every window point whose ray meets the capsule.
struct ProxyLine {
  Eigen::Vector2f start = Eigen::Vector2f::Zero(), end = Eigen::Vector2f::Zero();  // [window px]
  float width = 0.0f;                                                              // [px]
};

// The smallest covering rectangle along the line between the end spheres' pictures, grown by
// 0.51 px on every side, in a width x height picture; nothing where an end sphere comes within
// 1.5 radii of the eye plane (such capsules keep the quads of capsule.vert).
std::optional<ProxyLine> proxy_line(const Capsule& capsule, const Camera& camera,
                                    const WindowRays& rays, int width, int height);

}  // namespace flocsim::render
