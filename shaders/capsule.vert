#version 450 core
// One instance per capsule: the vertices of a unit cube are mapped onto the capsule's tight,
// oriented bounding box; capsule.frag ray-casts the capsule in the pixels it covers.

layout(location = 0) in vec3 corner;            // cube corner in {-1, 1}^3
layout(location = 1) in vec4 end_a_radius;      // cylinder axis start [b], radius [b]
layout(location = 2) in vec3 end_b;             // cylinder axis end [b]
layout(location = 3) in vec3 color;             // linear RGB

uniform mat4 view_projection;

flat out vec3 capsule_a;
flat out vec3 capsule_b;
flat out float capsule_radius;
flat out vec3 capsule_color;

void main() {
  vec3 a = end_a_radius.xyz, b = end_b;
  float radius = end_a_radius.w;
  vec3 axis = b - a;
  float half_length = 0.5 * length(axis);
  vec3 p = half_length > 0.0 ? axis / (2.0 * half_length) : vec3(0.0, 0.0, 1.0);
  // Right-handed frame (u, v, p) keeps the cube's outward counter-clockwise winding.
  vec3 helper = abs(p.x) < 0.9 ? vec3(1.0, 0.0, 0.0) : vec3(0.0, 1.0, 0.0);
  vec3 u = normalize(cross(helper, p));
  vec3 v = cross(p, u);
  // Slightly inflated so that the silhouette never touches the box faces.
  float r = radius * 1.001;
  vec3 world_position = 0.5 * (a + b) + corner.x * r * u + corner.y * r * v +
                   corner.z * (half_length + r) * p;
  gl_Position = view_projection * vec4(world_position, 1.0);
  capsule_a = a;
  capsule_b = b;
  capsule_radius = radius;
  capsule_color = color;
}
