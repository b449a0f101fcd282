#include "render/renderer.h"

#define GL_GLEXT_PROTOTYPES
#include <GL/glcorearb.h>
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <tuple>

#include "render/caption.h"
#include "render/proxy.h"
#include "render/shader.h"

namespace flocsim::render {
namespace {

const Eigen::Vector3f box_edge_color{0.15f, 0.15f, 0.15f};
// Key light from the viewer's upper left, in eye coordinates (x right, y up, z towards viewer).
const Eigen::Vector3f light_in_eye_space = Eigen::Vector3f(-0.35f, 0.6f, 0.72f).normalized();
constexpr int max_samples_in_shader = 8;  // size of capsule.frag's sample_offsets

// The proxy quad of capsule.vert as a triangle strip: (along the axis, across) in {-1, 1}^2. Its
// first two vertices are the ends of a proxy line.
constexpr float quad_strip[8] = {-1, -1, 1, -1, -1, 1, 1, 1};
constexpr int floats_per_instance = 60;

#ifndef GL_PACK_INVERT_MESA
#define GL_PACK_INVERT_MESA 0x8758  // GL_MESA_pack_invert: glReadPixels writes the top row first
#endif

// Proxy lines are clipped to the viewport as segments, which would cut the corners of a wide
// line whose end lies outside the picture; their draws use a viewport this much larger on every
// side [px] (more than half the widest line), so that the cuts fall outside the picture.
constexpr int line_guard = 256;
constexpr float widest_line = 250.0f;  // [px]; llvmpipe draws lines up to 255 px wide
// Proxy lines of widths within this factor share one draw, at the largest of their widths.
constexpr double line_width_step = 1.1;

void check_gl(const char* stage) {
  const GLenum error = glGetError();
  if (error != GL_NO_ERROR)
    throw std::runtime_error(fmt::format("OpenGL error 0x{:04x} during {}", error, stage));
}

// One instanced draw: instances [first, first + count), as proxy lines of one width or as quads.
struct Batch {
  bool clip_to_box = false;
  bool line = false;
  float line_width = 0.0f;  // [px]
  GLuint first = 0;
  GLsizei count = 0;
};

// Sorts the capsules into draws; `line_ends` receives the window-space ends of each capsule's
// proxy line (unused for quads), in the new order. Without `lines`, the order is kept: whole
// capsules, then the periodic images, all as quads. With it (multisampled pictures), each of the
// two groups starts with its capsules that have a proxy line, sorted by the line's width into
// draws of widths within line_width_step, then the rest as quads. A run of touching capsules of
// one colour (a fiber, or a fiber's image) moves as one, at its widest line, so that the
// capsules sharing a joint keep their order and the depth ties there resolve as before.
std::vector<Batch> order_draws(std::vector<Capsule>& capsules, std::vector<ProxyLine>& line_ends,
                               const Camera& camera, int width, int height, bool lines) {
  std::vector<Batch> batches;
  const WindowRays rays = window_rays(camera, width, height);
  std::vector<Capsule> ordered;
  ordered.reserve(capsules.size());
  line_ends.clear();
  line_ends.reserve(capsules.size());
  for (const bool clip_to_box : {false, true}) {
    std::vector<std::size_t> group;
    for (std::size_t i = 0; i < capsules.size(); ++i)
      if (capsules[i].clip_to_box == clip_to_box) group.push_back(i);
    if (group.empty()) continue;
    struct Run {
      std::size_t begin, end;  // positions in `group`
      bool has_lines;          // every capsule of the run has a proxy line
      float line_width;        // the widest of them [px]
      int width_class;         // -1: drawn as quads
    };
    std::vector<Run> runs;
    std::vector<std::optional<ProxyLine>> proxies(group.size());
    for (std::size_t k = 0; k < group.size(); ++k) {
      const Capsule& c = capsules[group[k]];
      if (lines) proxies[k] = proxy_line(c, camera, rays, width, height);
      const Capsule* previous = k > 0 ? &capsules[group[k - 1]] : nullptr;
      if (!previous || c.color != previous->color || (c.a - previous->b).norm() > c.radius)
        runs.push_back({k, k, lines, 1.0f, -1});
      Run& run = runs.back();
      run.end = k + 1;
      run.has_lines = run.has_lines && proxies[k] && proxies[k]->width <= widest_line;
      if (run.has_lines) run.line_width = std::max(run.line_width, proxies[k]->width);
    }
    for (Run& run : runs)
      if (run.has_lines)
        run.width_class =
            int(std::ceil(std::log(double(run.line_width)) / std::log(line_width_step)));
    std::stable_sort(runs.begin(), runs.end(), [](const Run& p, const Run& q) {
      return p.has_lines != q.has_lines ? p.has_lines : p.width_class < q.width_class;
    });
    for (std::size_t r = 0; r < runs.size(); ++r) {
      const Run& run = runs[r];
      if (r == 0 || run.width_class != runs[r - 1].width_class)
        batches.push_back({clip_to_box, run.has_lines, 1.0f, GLuint(ordered.size()), 0});
      Batch& batch = batches.back();
      if (run.has_lines) batch.line_width = std::max(batch.line_width, run.line_width);
      for (std::size_t k = run.begin; k < run.end; ++k) {
        ordered.push_back(capsules[group[k]]);
        line_ends.push_back(proxies[k].value_or(ProxyLine{}));
        ++batch.count;
      }
    }
  }
  capsules = std::move(ordered);
  return batches;
}

}  // namespace

struct Renderer::Gl {
  // capsule.frag variants, built on first use: (clip to box, orthographic, samples, proxy lines)
  // -> program.
  std::map<std::tuple<bool, bool, int, bool>, GLuint> programs;
  GLuint vertex_array = 0;
  GLuint quad_buffer = 0;
  GLuint instance_buffer = 0;
  // Multisampled target, and the single-sample target it is resolved into and read from.
  GLuint msaa_framebuffer = 0, msaa_color = 0, msaa_depth = 0;
  GLuint resolve_framebuffer = 0, resolve_color = 0, resolve_depth = 0;
  int width = 0, height = 0, requested_samples = 0;
  int samples = 1;                    // what the implementation gave
  std::vector<float> sample_offsets;  // (x, y) in the pixel, per sample
  std::unique_ptr<Font> font;         // loaded on the first caption

  GLuint program(bool clip_to_box, bool orthographic, bool line) {
    GLuint& name = programs[{clip_to_box, orthographic, samples, line}];
    if (name == 0)
      name = build_program("capsule.vert", "capsule.frag",
                           fmt::format("#define CLIP_TO_BOX {}\n#define ORTHOGRAPHIC {}\n#define "
                                       "SAMPLE_COUNT {}\n#define PROXY_LINE {}\n",
                                       int(clip_to_box), int(orthographic), samples, int(line)));
    return name;
  }

  void release_targets() {
    const GLuint framebuffers[] = {msaa_framebuffer, resolve_framebuffer};
    const GLuint renderbuffers[] = {msaa_color, msaa_depth, resolve_color, resolve_depth};
    glDeleteFramebuffers(2, framebuffers);
    glDeleteRenderbuffers(4, renderbuffers);
    msaa_framebuffer = msaa_color = msaa_depth = 0;
    resolve_framebuffer = resolve_color = resolve_depth = 0;
  }

  // Colour + depth targets of w x h pixels; `sample_count` > 1 adds the multisampled one.
  void make_targets(int w, int h, int sample_count) {
    if (w == width && h == height && sample_count == requested_samples) return;
    release_targets();
    auto make = [&](GLuint& framebuffer, GLuint& color, GLuint& depth, int n) {
      glGenFramebuffers(1, &framebuffer);
      glGenRenderbuffers(1, &color);
      glGenRenderbuffers(1, &depth);
      glBindRenderbuffer(GL_RENDERBUFFER, color);
      glRenderbufferStorageMultisample(GL_RENDERBUFFER, n, GL_RGBA8, w, h);
      glBindRenderbuffer(GL_RENDERBUFFER, depth);
      glRenderbufferStorageMultisample(GL_RENDERBUFFER, n, GL_DEPTH_COMPONENT32F, w, h);
      glBindFramebuffer(GL_FRAMEBUFFER, framebuffer);
      glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, color);
      glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth);
      const GLenum status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
      if (status != GL_FRAMEBUFFER_COMPLETE)
        throw std::runtime_error(fmt::format(
            "framebuffer {}x{} with {} samples is incomplete (status 0x{:04x})", w, h, n, status));
    };
    make(resolve_framebuffer, resolve_color, resolve_depth, 0);
    samples = 1;
    sample_offsets = {0.5f, 0.5f};
    if (sample_count > 1) {
      make(msaa_framebuffer, msaa_color, msaa_depth, sample_count);
      glGetIntegerv(GL_SAMPLES, &samples);  // the implementation may round the count up
      if (samples > max_samples_in_shader)
        throw std::runtime_error(fmt::format("framebuffer has {} samples, the shader takes {}",
                                             samples, max_samples_in_shader));
      sample_offsets.resize(std::size_t(2 * samples));
      for (int s = 0; s < samples; ++s)
        glGetMultisamplefv(GL_SAMPLE_POSITION, GLuint(s), &sample_offsets[std::size_t(2 * s)]);
    }
    check_gl("framebuffer allocation");
    width = w, height = h, requested_samples = sample_count;
  }

  // With `quadratics` (multisampled pictures), each whole capsule's CoverageQuadratics and
  // RayHitForms about the middle of its proxy line, or about its centre's window position where it
  // has none.
  void upload(const std::vector<Capsule>& capsules, const std::vector<ProxyLine>& line_ends,
              const Camera& camera, bool quadratics) {
    std::vector<float> instances;
    instances.reserve(capsules.size() * floats_per_instance);
    const WindowRays rays = window_rays(camera, width, height);
    const Eigen::Matrix4d view_projection =
        camera.projection.cast<double>() * camera.view.cast<double>();
    for (std::size_t i = 0; i < capsules.size(); ++i) {
      const Capsule& c = capsules[i];
      const ProxyLine& l = line_ends[i];
      CoverageQuadratics coverage;
      RayHitForms hit;
      if (quadratics && !c.clip_to_box) {
        Eigen::Vector2d origin = 0.5 * (l.start + l.end).cast<double>();
        if (l.width == 0.0f) {
          const Eigen::Vector4d clip =
              view_projection * (0.5 * (c.a + c.b)).cast<double>().homogeneous();
          origin = clip.w() > 0.0 ? Eigen::Vector2d((clip.x() / clip.w() + 1.0) * 0.5 * width,
                                                    (clip.y() / clip.w() + 1.0) * 0.5 * height)
                                  : Eigen::Vector2d::Zero();
        }
        coverage = coverage_quadratics(c, camera, rays, origin);
        hit = ray_hit_forms(c, camera, rays, origin);
      }
      const float data[16] = {c.a.x(),     c.a.y(),     c.a.z(),     c.radius,
                              c.b.x(),     c.b.y(),     c.b.z(),     0.0f,
                              c.color.x(), c.color.y(), c.color.z(), 0.0f,
                              l.start.x(), l.start.y(), l.end.x(),   l.end.y()};
      instances.insert(instances.end(), std::begin(data), std::end(data));
      instances.push_back(coverage.origin.x());
      instances.push_back(coverage.origin.y());
      instances.insert(instances.end(), coverage.coefficients.begin(), coverage.coefficients.end());
      instances.insert(instances.end(), hit.coefficients.begin(), hit.coefficients.end());
    }
    glBindBuffer(GL_ARRAY_BUFFER, instance_buffer);
    glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(instances.size() * sizeof(float)), instances.data(),
                 GL_STREAM_DRAW);
  }

  void clear() {
    glBindFramebuffer(GL_FRAMEBUFFER, samples > 1 ? msaa_framebuffer : resolve_framebuffer);
    glViewport(0, 0, width, height);
    glClearColor(1.0f, 1.0f, 1.0f, 1.0f);
    glClearDepth(1.0);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  }

  // One batch of instances with the whole or the clipped program.
  void draw(const Camera& camera, const Eigen::Vector3f& box_max, const Batch& batch) {
    if (batch.count == 0) return;
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glDisable(GL_CULL_FACE);   // quads face the camera either way round
    glEnable(GL_DEPTH_CLAMP);  // proxies are never cut by the near and far planes
    // Per-sample coverage comes from the fragment shader's own test (gl_SampleMask): the shader
    // runs once per pixel, not per sample.
    glDisable(GL_SAMPLE_SHADING);
    if (samples > 1) glEnable(GL_MULTISAMPLE);

    const Eigen::Matrix4f view_projection = camera.projection * camera.view;
    const Eigen::Vector3f light = camera.view.block<3, 3>(0, 0).transpose() * light_in_eye_space;
    const WindowRays rays = window_rays(camera, width, height);
    const Eigen::Vector3f far_origin = rays.far_origin.cast<float>();
    const Eigen::Vector3f far_dx = rays.far_dx.cast<float>(), far_dy = rays.far_dy.cast<float>();
    const GLuint p = program(batch.clip_to_box, camera.orthographic, batch.line);
    glUseProgram(p);
    glUniformMatrix4fv(glGetUniformLocation(p, "view_projection"), 1, GL_FALSE,
                       view_projection.data());
    // Perspective: the clip (z, w) of eye + t (far point - eye) is clip_eye + t (clip_far -
    // clip_eye) for every window position, as all far points have the same clip (z, w).
    const Eigen::Matrix4d view_projection_d =
        camera.projection.cast<double>() * camera.view.cast<double>();
    const Eigen::Vector4d clip_eye = view_projection_d * camera.eye.cast<double>().homogeneous();
    const Eigen::Vector4d clip_far = view_projection_d * rays.far_origin.homogeneous();
    const Eigen::Vector4f depth_from_t(float(clip_eye.z()), float(clip_eye.w()),
                                       float(clip_far.z() - clip_eye.z()),
                                       float(clip_far.w() - clip_eye.w()));
    glUniform4fv(glGetUniformLocation(p, "depth_from_t"), 1, depth_from_t.data());
    glUniform3fv(glGetUniformLocation(p, "far_origin"), 1, far_origin.data());
    glUniform3fv(glGetUniformLocation(p, "far_dx"), 1, far_dx.data());
    glUniform3fv(glGetUniformLocation(p, "far_dy"), 1, far_dy.data());
    glUniform3fv(glGetUniformLocation(p, "eye"), 1, camera.eye.data());
    const float pixel_pad =
        0.05f * (camera.orthographic ? camera.pixel_size
                                     : camera.pixel_size / (camera.eye - 0.5f * box_max).norm());
    glUniform1f(glGetUniformLocation(p, "pixel_pad"), pixel_pad);
    glUniform3fv(glGetUniformLocation(p, "view_direction"), 1, camera.forward.data());
    glUniform3fv(glGetUniformLocation(p, "box_max"), 1, box_max.data());
    glUniform3fv(glGetUniformLocation(p, "light_direction"), 1, light.data());
    glUniform2fv(glGetUniformLocation(p, "sample_offsets"), samples, sample_offsets.data());
    glBindVertexArray(vertex_array);
    if (batch.line) {
      // Window [px] -> normalised device coordinates of the enlarged viewport.
      const float guarded_width = float(width + 2 * line_guard);
      const float guarded_height = float(height + 2 * line_guard);
      glViewport(-line_guard, -line_guard, width + 2 * line_guard, height + 2 * line_guard);
      glUniform4f(glGetUniformLocation(p, "window_to_ndc"), 2.0f / guarded_width,
                  2.0f / guarded_height, 2.0f * float(line_guard) / guarded_width - 1.0f,
                  2.0f * float(line_guard) / guarded_height - 1.0f);
      glLineWidth(batch.line_width);
      glDrawArraysInstancedBaseInstance(GL_LINES, 0, 2, batch.count, batch.first);
    } else {
      glViewport(0, 0, width, height);
      glDrawArraysInstancedBaseInstance(GL_TRIANGLE_STRIP, 0, 4, batch.count, batch.first);
    }
  }

  // Whether proxy lines can be used: multisampled (lines are then rectangles), and room for the
  // guard band around the picture.
  bool lines_allowed() const {
    if (samples <= 1) return false;
    GLint max_viewport[2] = {0, 0};
    glGetIntegerv(GL_MAX_VIEWPORT_DIMS, max_viewport);
    GLfloat line_widths[2] = {1.0f, 1.0f};
    glGetFloatv(GL_ALIASED_LINE_WIDTH_RANGE, line_widths);
    return width + 2 * line_guard <= max_viewport[0] &&
           height + 2 * line_guard <= max_viewport[1] && line_widths[1] >= widest_line;
  }

  // Resolves the samples (blit) and reads the picture back, top row first.
  Image read_image() {
    if (samples > 1) {
      glBindFramebuffer(GL_READ_FRAMEBUFFER, msaa_framebuffer);
      glBindFramebuffer(GL_DRAW_FRAMEBUFFER, resolve_framebuffer);
      glBlitFramebuffer(0, 0, width, height, 0, 0, width, height, GL_COLOR_BUFFER_BIT, GL_NEAREST);
    }
    glBindFramebuffer(GL_READ_FRAMEBUFFER, resolve_framebuffer);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    // OpenGL rows run bottom-up; GL_MESA_pack_invert reads them top row first.
    glPixelStorei(GL_PACK_INVERT_MESA, GL_TRUE);
    Image image(width, height);
    glReadPixels(0, 0, width, height, GL_RGBA, GL_UNSIGNED_BYTE, image.rgba.data());
    glPixelStorei(GL_PACK_INVERT_MESA, GL_FALSE);
    check_gl("rendering");
    return image;
  }
};

Renderer::Renderer(int threads) : context_(threads), gl_(std::make_unique<Gl>()) {
  glGenVertexArrays(1, &gl_->vertex_array);
  glBindVertexArray(gl_->vertex_array);

  glGenBuffers(1, &gl_->quad_buffer);
  glBindBuffer(GL_ARRAY_BUFFER, gl_->quad_buffer);
  glBufferData(GL_ARRAY_BUFFER, sizeof(quad_strip), quad_strip, GL_STATIC_DRAW);
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, 0, nullptr);

  // Per capsule, 60 floats: (a, radius), (b, unused), (rgb, unused), proxy line ends [window px],
  // CoverageQuadratics (origin, then the 30 coefficients), RayHitForms (12 coefficients).
  glGenBuffers(1, &gl_->instance_buffer);
  glBindBuffer(GL_ARRAY_BUFFER, gl_->instance_buffer);
  constexpr GLsizei stride = floats_per_instance * sizeof(float);
  for (GLuint attribute = 1; attribute <= 15; ++attribute) {
    glEnableVertexAttribArray(attribute);
    glVertexAttribPointer(
        attribute, attribute == 2 || attribute == 3 ? 3 : 4, GL_FLOAT, GL_FALSE, stride,
        reinterpret_cast<const void*>(std::size_t(attribute - 1) * 4 * sizeof(float)));
    glVertexAttribDivisor(attribute, 1);
  }
  check_gl("renderer set-up");
}

Renderer::~Renderer() {
  context_.make_current();
  gl_->release_targets();
  const GLuint buffers[] = {gl_->quad_buffer, gl_->instance_buffer};
  glDeleteBuffers(2, buffers);
  glDeleteVertexArrays(1, &gl_->vertex_array);
  for (const auto& [key, program] : gl_->programs) glDeleteProgram(program);
}

Image Renderer::render(const Frame& frame, const RenderOptions& options) {
  if (options.width < 1 || options.height < 1 || options.width > 16384 || options.height > 16384)
    throw std::invalid_argument(
        fmt::format("image size {}x{} is outside 1..16384", options.width, options.height));
  context_.make_current();
  GLint max_samples = 1;
  glGetIntegerv(GL_MAX_SAMPLES, &max_samples);
  max_samples = std::min(max_samples, max_samples_in_shader);
  if (options.samples < 1 || options.samples > max_samples)
    throw std::invalid_argument(
        fmt::format("samples = {}: this OpenGL allows 1..{}", options.samples, max_samples));

  std::vector<Capsule> capsules =
      fiber_capsules(frame, options.color, options.single_color, options.periodic_images);
  const Camera camera = options.fit_contents
                            ? fit_camera_around(options.view,
                                                bounds(capsules)
                                                    .extend(Eigen::Vector3f::Zero())
                                                    .extend(frame.box_edges.cast<float>()),
                                                options.width, options.height)
                            : fit_camera(options.view, frame.box_edges, bounds(capsules),
                                         options.width, options.height);
  if (options.draw_box) {
    const auto edge_radius = float(0.5 * options.box_edge_width) * camera.pixel_size;
    const std::vector<Capsule> edges =
        box_edge_capsules(frame.box_edges, edge_radius, box_edge_color);
    capsules.insert(capsules.end(), edges.begin(), edges.end());
  }
  gl_->make_targets(options.width, options.height, options.samples);
  std::vector<ProxyLine> line_ends;
  const std::vector<Batch> batches =
      order_draws(capsules, line_ends, camera, options.width, options.height, gl_->lines_allowed());
  gl_->upload(capsules, line_ends, camera, gl_->samples > 1);
  gl_->clear();
  const Eigen::Vector3f box_max = frame.box_edges.cast<float>();
  for (const Batch& batch : batches) gl_->draw(camera, box_max, batch);
  Image image = gl_->read_image();

  if (!options.caption.empty()) {
    if (!gl_->font) gl_->font = std::make_unique<Font>();
    draw_caption(image, options.caption, *gl_->font, options.caption_height);
  }
  return image;
}

}  // namespace flocsim::render
