#version 450 core
// One instance per capsule, drawn as a quad that covers its silhouette; capsule.frag ray-casts
// the capsule in the pixels the quad covers. The quad lies in the plane through the capsule
// centre facing the camera; its depth is irrelevant since capsule.frag writes gl_FragDepth.
// ORTHOGRAPHIC (defined by the renderer) selects parallel rays along view_direction. PROXY_LINE 1:
// the proxy is instead a wide line between two window positions that the renderer computed
// (render/proxy.cpp), drawn in a viewport enlarged by a guard band.

layout(location = 0) in vec2 corner;        // quad corner in {-1, 1}^2: (along axis, across)
layout(location = 1) in vec4 end_a_radius;  // cylinder axis start [b], radius [b]
layout(location = 2) in vec3 end_b;         // cylinder axis end [b]
layout(location = 3) in vec3 color;         // linear RGB
layout(location = 4) in vec4 line_ends;     // PROXY_LINE: the line's ends [window px]
// QUADRATIC_COVERAGE: render/proxy.h's CoverageQuadratics, origin (xy) then 30 coefficients.
layout(location = 5) in vec4 quadratics[8];
// QUADRATIC_COVERAGE: render/proxy.h's RayHitForms, 12 coefficients.
layout(location = 13) in vec4 hit_form_coefficients[3];

uniform mat4 view_projection;
uniform vec3 eye;             // [b], perspective cameras
uniform vec3 view_direction;  // unit, orthographic cameras
// A twentieth of a pixel [b] (perspective: per unit distance from the eye), added to the quad so
// that fixed-point rasterisation never trims a silhouette sample.
uniform float pixel_pad;
uniform vec4 window_to_ndc;  // PROXY_LINE: ndc = window position * xy + zw

flat out vec3 capsule_a;
flat out vec3 capsule_b;
flat out float capsule_radius;
flat out vec3 capsule_color;
flat out vec4 coverage[8];
flat out vec4 hit_forms[3];

void main() {
  vec3 a = end_a_radius.xyz, b = end_b;
  float r = end_a_radius.w;
  capsule_a = a;
  capsule_b = b;
  capsule_radius = r;
  capsule_color = color;
  for (int i = 0; i < 8; ++i) coverage[i] = quadratics[i];
  for (int i = 0; i < 3; ++i) hit_forms[i] = hit_form_coefficients[i];
#if PROXY_LINE
  vec2 end = corner.x < 0.0 ? line_ends.xy : line_ends.zw;
  gl_Position = vec4(end * window_to_ndc.xy + window_to_ndc.zw, 0.0, 1.0);
#else
  vec3 centre = 0.5 * (a + b);
#if ORTHOGRAPHIC
  // The silhouette is the stadium of radius r around the axis projected along the view.
  vec3 n = view_direction;
  vec3 a_in_plane = a - dot(a - centre, n) * n;
  vec3 b_in_plane = b - dot(b - centre, n) * n;
  float reach = r + pixel_pad;
#else
  // Central projection from the eye onto the plane at distance D: the axis maps to the segment
  // between the projected ends, and a sphere of radius r around an axis point at distance
  // rho >= rho_min, seen at angle theta <= theta_max from the plane normal, to an ellipse within
  // D tan(alpha) / cos^2(theta + alpha) of its projected centre, sin(alpha) = r / rho_min.
  vec3 n = normalize(centre - eye);
  float D = dot(centre - eye, n);
  vec3 to_a = a - eye, to_b = b - eye;
  vec3 a_in_plane = eye + to_a * (D / dot(to_a, n));
  vec3 b_in_plane = eye + to_b * (D / dot(to_b, n));
  vec3 ba = b - a;
  float nearest = dot(ba, ba) > 0.0 ? clamp(dot(eye - a, ba) / dot(ba, ba), 0.0, 1.0) : 0.0;
  float rho_min = length(a + nearest * ba - eye);
  float alpha = asin(min(r / rho_min, 0.99));
  float theta_max = acos(min(min(dot(normalize(to_a), n), dot(normalize(to_b), n)), 1.0));
  float c = cos(min(theta_max + alpha, 1.5));
  float reach = 1.02 * D * tan(alpha) / (c * c) + pixel_pad * D;  // 2% to spare
#endif
  vec3 along = b_in_plane - a_in_plane;
  float half_length = 0.5 * length(along);
  // Unit vectors in the plane: s along the projected axis (any, for an axis along the view), t
  // across it.
  vec3 helper = abs(n.x) < 0.9 ? vec3(1.0, 0.0, 0.0) : vec3(0.0, 1.0, 0.0);
  vec3 s = half_length > 1.0e-6 * r ? along / (2.0 * half_length) : normalize(cross(n, helper));
  vec3 t = cross(n, s);
  vec3 world_position = 0.5 * (a_in_plane + b_in_plane) + corner.x * (half_length + reach) * s +
                        corner.y * reach * t;
  gl_Position = view_projection * vec4(world_position, 1.0);
#endif
}
