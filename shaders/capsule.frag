#version 450 core
// Ray-cast spherocylinder (capsule) impostor with Blinn–Phong shading.
//
// Antialiasing without sample-rate shading: the silhouette of a capsule is exactly the set of
// rays passing within its radius of the axis segment, a cheap test made for every MSAA sample of
// the pixel to form gl_SampleMask; the full intersection, lighting and depth are computed once
// per pixel: with several samples and no cut, at the centre (where only samples are covered, at
// the silhouette point nearest to the centre's ray); otherwise at the centre, or at a covered
// sample when the centre misses.
//
// The renderer defines, one program per combination (llvmpipe runs both sides of a branch for a
// block of fragments, and unrolls loops of constant length):
//   CLIP_TO_BOX   1 for periodic images, cut by the box: the cut shapes their outline too, so each
//                 sample runs the full intersection;
//   ORTHOGRAPHIC  1 for parallel rays along view_direction, 0 for rays from the eye;
//   SAMPLE_COUNT  MSAA samples per pixel (1: the pixel centre).
//
// With several samples and no cut, the coverage test is instead five quadratics in the window
// position that the renderer computed per capsule (render/proxy.h, CoverageQuadratics): the
// same set, at a fraction of the cost of casting a ray per sample.
//
// The capsule is convex, so a ray meets it in one interval [t_in, t_out]: the union of the
// intervals of its finite cylinder and of its two end spheres. A cut shows the solid section
// where a box face passes through the capsule.

flat in vec3 capsule_a;
flat in vec3 capsule_b;
flat in float capsule_radius;
flat in vec3 capsule_color;
flat in vec4 coverage[8];  // CoverageQuadratics: origin, then 5 x (c0, cx, cy, cxx, cxy, cyy)
flat in vec4 hit_forms[3];  // RayHitForms, about the same origin

uniform mat4 view_projection;
// The far-plane point under window position q [px] is far_origin + q.x far_dx + q.y far_dy.
// Orthographic rays pass through it along view_direction; perspective rays run from the eye to it.
uniform vec3 far_origin;
uniform vec3 far_dx;
uniform vec3 far_dy;
uniform vec3 eye;               // [b], perspective cameras
// Perspective cameras: clip (z, w) of window_ray's origin + t direction is xy + t zw.
uniform vec4 depth_from_t;
uniform vec3 view_direction;    // unit, orthographic cameras
uniform vec3 box_max;           // the box is [0, box_max) [b]
uniform vec3 light_direction;   // unit, towards the light
uniform vec2 sample_offsets[SAMPLE_COUNT];  // sample positions within the pixel, in [0, 1)^2

layout(location = 0) out vec4 frag_color;

const float infinity = 1.0e30;
const vec2 empty = vec2(infinity, -infinity);

struct Ray {
  vec3 origin;
  vec3 direction;  // unit
};

struct Hit {
  bool found;
  vec3 position;  // [b]
  int box_axis;   // -1: on the capsule surface; else the axis of the box face of a cut
};

// Squared distance [b^2] between the line origin + t direction (unit) and the capsule axis.
float axis_distance_squared(vec3 origin, vec3 direction) {
  vec3 ba = capsule_b - capsule_a;
  vec3 w = capsule_a - origin;
  w -= dot(w, direction) * direction;           // a, seen across the ray
  vec3 e = ba - dot(ba, direction) * direction;  // the axis, seen across the ray
  float ee = dot(e, e);
  float s = ee > 0.0 ? clamp(-dot(w, e) / ee, 0.0, 1.0) : 0.5;
  vec3 gap = w + s * e;
  return dot(gap, gap);
}

// Direction (unnormalised for perspective) and a point of the ray through window position
// `pixel` [px].
void window_ray(vec2 pixel, out vec3 origin, out vec3 direction) {
  vec3 far_point = far_origin + pixel.x * far_dx + pixel.y * far_dy;
#if ORTHOGRAPHIC
  origin = far_point;
  direction = view_direction;
#else
  origin = eye;
  direction = far_point - eye;
#endif
}

// The same ray with a unit direction and its origin moved to the point nearest the capsule
// centre, so that the intersection quadratics work with numbers of the capsule's size.
Ray pixel_ray(vec2 pixel) {
  Ray ray;
  window_ray(pixel, ray.origin, ray.direction);
  ray.direction = normalize(ray.direction);
  vec3 centre = 0.5 * (capsule_a + capsule_b);
  ray.origin += dot(centre - ray.origin, ray.direction) * ray.direction;
  return ray;
}

// Whether the ray through window position `pixel` [px] passes within the capsule radius of the
// axis: exactly the capsule's silhouette.
bool covers(vec2 pixel) {
  vec3 origin, direction;
  window_ray(pixel, origin, direction);
  return axis_distance_squared(origin, normalize(direction)) <= capsule_radius * capsule_radius;
}

// Quadratic k of the coverage set at window offset d [px] from its origin.
float coverage_quadratic(int k, vec2 d) {
  float c[32] = float[32](coverage[0].x, coverage[0].y, coverage[0].z, coverage[0].w,
                          coverage[1].x, coverage[1].y, coverage[1].z, coverage[1].w,
                          coverage[2].x, coverage[2].y, coverage[2].z, coverage[2].w,
                          coverage[3].x, coverage[3].y, coverage[3].z, coverage[3].w,
                          coverage[4].x, coverage[4].y, coverage[4].z, coverage[4].w,
                          coverage[5].x, coverage[5].y, coverage[5].z, coverage[5].w,
                          coverage[6].x, coverage[6].y, coverage[6].z, coverage[6].w,
                          coverage[7].x, coverage[7].y, coverage[7].z, coverage[7].w);
  int i = 2 + 6 * k;
  return c[i] + d.x * (c[i + 1] + d.x * c[i + 3] + d.y * c[i + 4]) +
         d.y * (c[i + 2] + d.y * c[i + 5]);
}

// covers() from the quadratics: a sphere, or the cylinder between the ends.
bool covers_quadratic(vec2 pixel) {
  vec2 d = pixel - coverage[0].xy;
  return coverage_quadratic(0, d) >= 0.0 || coverage_quadratic(1, d) >= 0.0 ||
         (coverage_quadratic(2, d) >= 0.0 && coverage_quadratic(3, d) >= 0.0 &&
          coverage_quadratic(4, d) >= 0.0);
}

#if !CLIP_TO_BOX && SAMPLE_COUNT > 1
// RayHitForms' quadratic (i = 0) or affine form starting at coefficient i, at window offset d
// [px].
float hit_form(int i, vec2 d) {
  float c[12] = float[12](hit_forms[0].x, hit_forms[0].y, hit_forms[0].z, hit_forms[0].w,
                          hit_forms[1].x, hit_forms[1].y, hit_forms[1].z, hit_forms[1].w,
                          hit_forms[2].x, hit_forms[2].y, hit_forms[2].z, hit_forms[2].w);
  float value = c[i] + d.x * c[i + 1] + d.y * c[i + 2];
  return i == 0 ? value + d.x * (d.x * c[3] + d.y * c[4]) + d.y * d.y * c[5] : value;
}

// cast_ray's first hit on the ray origin + t direction of window_ray through `pixel`: the
// cylinder's near root if the hit lies between the caps, else the near root of the end sphere on
// that side. The discriminants are coverage quadratics, and the cylinder's equation comes from
// the capsule's RayHitForms. A ray that misses the capsule (a pixel centre outside its
// silhouette, with covered samples) gets the point of the silhouette nearest to it: each
// negative discriminant counts as zero.
float first_hit_from_forms(vec2 pixel, vec3 origin, vec3 direction) {
  vec2 d = pixel - coverage[0].xy;
  vec3 ba = capsule_b - capsule_a;
  float baba = dot(ba, ba);
  float axis_k2 = hit_form(0, d), axis_k1 = hit_form(6, d);
  float axial_along_ray = dot(ba, direction), ray_k2 = dot(direction, direction);
  bool tube = axis_k2 > 1.0e-7 * baba * ray_k2;  // else the axis lies along the ray
  float t_tube = (-axis_k1 - sqrt(max(baba * coverage_quadratic(2, d), 0.0))) / axis_k2;
  float axial = hit_form(9, d) + t_tube * axial_along_ray;  // times |ba|
  // Which cap: the side of the cylinder hit or, along the axis, the end the ray meets first.
  bool cap_a = tube ? axial <= 0.0 : axial_along_ray > 0.0;
  float end = cap_a ? coverage_quadratic(0, d) : coverage_quadratic(1, d);
  float end_k1 = dot(origin - (cap_a ? capsule_a : capsule_b), direction);
  float t_end = (-end_k1 - sqrt(max(end, 0.0))) / ray_k2;
  return tube && axial > 0.0 && axial < baba ? t_tube : t_end;
}
#endif

vec2 sphere_interval(Ray ray, vec3 centre) {
  vec3 oc = ray.origin - centre;
  float b = dot(oc, ray.direction);
  float h = b * b - (dot(oc, oc) - capsule_radius * capsule_radius);
  if (h < 0.0) return empty;
  h = sqrt(h);
  return vec2(-b - h, -b + h);
}

// Finite cylinder: the infinite cylinder's interval intersected with the slab between the caps.
vec2 cylinder_interval(Ray ray) {
  vec3 ba = capsule_b - capsule_a, oa = ray.origin - capsule_a;
  float baba = dot(ba, ba);
  if (baba == 0.0) return empty;
  float bard = dot(ba, ray.direction), baoa = dot(ba, oa);
  float k2 = baba - bard * bard;  // baba |direction across the axis|^2
  float k1 = baba * dot(oa, ray.direction) - baoa * bard;
  float k0 = baba * dot(oa, oa) - baoa * baoa - capsule_radius * capsule_radius * baba;
  vec2 t;
  if (k2 > 1.0e-7 * baba) {
    float h = k1 * k1 - k2 * k0;
    if (h < 0.0) return empty;
    h = sqrt(h);
    t = vec2(-k1 - h, -k1 + h) / k2;
  } else {
    if (k0 > 0.0) return empty;  // parallel to the axis, outside the cylinder
    t = vec2(-infinity, infinity);
  }
  vec2 slab;
  if (abs(bard) > 1.0e-7 * baba) {
    slab = vec2(-baoa, baba - baoa) / bard;
    if (slab.x > slab.y) slab = slab.yx;
  } else {
    if (baoa < 0.0 || baoa > baba) return empty;
    slab = vec2(-infinity, infinity);
  }
  return vec2(max(t.x, slab.x), min(t.y, slab.y));
}

vec2 union_interval(vec2 p, vec2 q) {
  if (p.x > p.y) return q;
  if (q.x > q.y) return p;
  return vec2(min(p.x, q.x), max(p.y, q.y));
}

#if !CLIP_TO_BOX
// First hit only: the cylinder's near root if it lies between the caps, else the near root of
// the end sphere on that side.
Hit cast_ray(Ray ray) {
  Hit hit = Hit(false, vec3(0.0), -1);
  vec3 ba = capsule_b - capsule_a, oa = ray.origin - capsule_a;
  float baba = dot(ba, ba), bard = dot(ba, ray.direction), baoa = dot(ba, oa);
  float k2 = baba - bard * bard;
  float k1 = baba * dot(oa, ray.direction) - baoa * bard;
  float k0 = baba * dot(oa, oa) - baoa * baoa - capsule_radius * capsule_radius * baba;
  float h = k1 * k1 - k2 * k0;
  float t = infinity;
  float y = -1.0;  // axial coordinate of the cylinder hit, times |ba|
  if (h >= 0.0 && k2 > 1.0e-7 * baba) {
    t = (-k1 - sqrt(h)) / k2;
    y = baoa + t * bard;
  }
  if (!(y > 0.0 && y < baba)) {
    // Which cap: the side of the cylinder hit or, without one, the end the ray meets first.
    bool cap_a = h >= 0.0 && k2 > 1.0e-7 * baba ? y <= 0.0 : bard > 0.0;
    vec2 span = sphere_interval(ray, cap_a ? capsule_a : capsule_b);
    if (span.x > span.y) return hit;
    t = span.x;
  }
  hit.found = true;
  hit.position = ray.origin + t * ray.direction;
  return hit;
}
#else
Hit cast_ray(Ray ray) {
  Hit hit = Hit(false, vec3(0.0), -1);
  vec2 span = cylinder_interval(ray);
  span = union_interval(span, sphere_interval(ray, capsule_a));
  span = union_interval(span, sphere_interval(ray, capsule_b));
  if (span.x > span.y) return hit;
  float t = span.x;
  // Slab test; axis-parallel rays get a tiny component so the bounds stay finite.
  vec3 tiny = vec3(1.0e-12);
  vec3 inverse = 1.0 / mix(ray.direction, tiny, lessThan(abs(ray.direction), tiny));
  vec3 t0 = -ray.origin * inverse, t1 = (box_max - ray.origin) * inverse;
  vec3 t_near = min(t0, t1), t_far = max(t0, t1);
  float box_in = max(max(t_near.x, t_near.y), t_near.z);
  float box_out = min(min(t_far.x, t_far.y), t_far.z);
  if (max(span.x, box_in) > min(span.y, box_out)) return hit;
  if (box_in > span.x) {
    t = box_in;
    hit.box_axis = box_in == t_near.x ? 0 : box_in == t_near.y ? 1 : 2;
  }
  hit.found = true;
  hit.position = ray.origin + t * ray.direction;
  return hit;
}
#endif

void main() {
  vec2 pixel_corner = floor(gl_FragCoord.xy);
  Ray shading_ray = pixel_ray(pixel_corner + 0.5);
  int mask = 0;
#if CLIP_TO_BOX
  // With one sample, the loop's only ray is the centre's.
  Hit shading = SAMPLE_COUNT == 1 ? Hit(false, vec3(0.0), -1) : cast_ray(shading_ray);
  for (int s = 0; s < SAMPLE_COUNT; ++s) {
    Ray sample_ray = pixel_ray(pixel_corner + sample_offsets[s]);
    Hit sample_hit = cast_ray(sample_ray);
    if (!sample_hit.found) continue;
    mask |= 1 << s;
    if (!shading.found) {
      shading = sample_hit;
      shading_ray = sample_ray;
    }
  }
#else
  vec2 shading_pixel = pixel_corner + 0.5;
  for (int s = 0; s < SAMPLE_COUNT; ++s) {
    vec2 sample_pixel = pixel_corner + sample_offsets[s];
    bool covered = SAMPLE_COUNT == 1 ? covers(sample_pixel) : covers_quadratic(sample_pixel);
    mask |= covered ? 1 << s : 0;
  }
  if (mask == 0) discard;
#if SAMPLE_COUNT > 1
  // Shaded at the pixel centre, as multisampling does, even where only samples are covered.
  Hit shading = Hit(true, vec3(0.0), -1);
  window_ray(shading_pixel, shading_ray.origin, shading_ray.direction);
  float t = first_hit_from_forms(shading_pixel, shading_ray.origin, shading_ray.direction);
  shading.position = shading_ray.origin + t * shading_ray.direction;
  shading_ray.direction = normalize(shading_ray.direction);
#else
  shading_ray = pixel_ray(shading_pixel);
  Hit shading = cast_ray(shading_ray);
#endif
#endif
  mask &= gl_SampleMaskIn[0];
  if (mask == 0 || !shading.found) discard;  // !found: a grazing ray the two tests round apart
  gl_SampleMask[0] = mask;

  vec3 normal;
  if (shading.box_axis >= 0) {
    normal = vec3(0.0);
    normal[shading.box_axis] = -sign(shading_ray.direction[shading.box_axis]);
  } else {
    vec3 ba = capsule_b - capsule_a;
    float baba = dot(ba, ba);
    float s = baba > 0.0 ? clamp(dot(shading.position - capsule_a, ba) / baba, 0.0, 1.0) : 0.0;
    normal = normalize(shading.position - (capsule_a + s * ba));
  }
  vec3 halfway = normalize(light_direction - shading_ray.direction);
  float diffuse = max(dot(normal, light_direction), 0.0);
  // x^48 by squaring: llvmpipe evaluates pow() as exp2(48 log2 x), two long polynomials.
  float x = max(dot(normal, halfway), 0.0);
  float x2 = x * x, x4 = x2 * x2, x8 = x4 * x4, x16 = x8 * x8;
  float specular = x16 * x16 * x16;
  vec3 shaded = capsule_color * (0.28 + 0.72 * diffuse) + vec3(0.25 * specular);
  frag_color = vec4(min(shaded, vec3(1.0)), 1.0);

#if !CLIP_TO_BOX && SAMPLE_COUNT > 1 && !ORTHOGRAPHIC
  vec2 clip = depth_from_t.xy + t * depth_from_t.zw;
  gl_FragDepth = 0.5 * (clip.x / clip.y) + 0.5;
#else
  vec4 clip = view_projection * vec4(shading.position, 1.0);
  gl_FragDepth = 0.5 * (clip.z / clip.w) + 0.5;
#endif
}
