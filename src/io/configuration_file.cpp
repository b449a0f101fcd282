#include "io/configuration_file.h"

#include <array>
#include <charconv>
#include <cmath>
#include <fstream>
#include <ostream>
#include <sstream>
#include <vector>

#include <fmt/format.h>

#include "dynamics/star_floc.h"
#include "io/h5md.h"

namespace flocsim {

namespace {

// A quaternion or axis this close to unit length is kept as written; one within
// kNormaliseTolerance is normalised (a hand-written file with a few digits); others are refused.
constexpr double kKeepTolerance = 1e-12;
constexpr double kNormaliseTolerance = 1e-3;

bool is_hdf5(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::array<char, 8> head{};
  in.read(head.data(), head.size());
  static constexpr std::array<char, 8> kSignature{'\x89', 'H', 'D', 'F', '\r', '\n', '\x1a', '\n'};
  return in.gcount() == 8 && head == kSignature;
}

ConfigurationFile read_h5md(const std::string& path, int frame) {
  try {
    const TrajectoryReader reader = TrajectoryReader::open(path);
    const std::int64_t frames = reader.frames();
    const std::int64_t k = frame < 0 ? frames + frame : frame;
    if (k < 0 || k >= frames)
      throw ConfigurationError(fmt::format(
          "{}: initial.frame = {}: the trajectory has {} frame{}; allowed: 0 .. {} or -1 .. -{}",
          path, frame, frames, frames == 1 ? "" : "s", frames - 1, frames));
    const Frame f = reader.read_frame(k);
    ConfigurationFile c;
    c.source = fmt::format("{} frame {} (strain {:.6g})", path, k, f.strain);
    const double phase = f.box.offset / f.box.side;  // in [0, 1)
    if (!(std::min(phase, 1.0 - phase) <= 1e-9))
      throw ConfigurationError(fmt::format(
          "{}: its Lees-Edwards offset is {:.6g} of the box side, and a new run starts at offset "
          "0, where the fibers near the z faces would meet other images; allowed: a frame at a "
          "whole strain (offset 0)",
          c.source, phase));
    c.state.set_fiber_lengths(reader.fiber_lengths());
    c.state.r = f.r;
    c.state.q = f.q;
    c.box_side = reader.box_side();
    const auto params = reader.parameters();
    const auto text = [&](const char* name) -> std::string {
      const auto it = params.find(name);
      if (it == params.end()) return "";
      if (const auto* d = std::get_if<double>(&it->second)) return fmt::format("{}", *d);
      if (const auto* s = std::get_if<std::string>(&it->second)) return *s;
      return fmt::format("{}", std::get<std::int64_t>(it->second));
    };
    c.aspect_ratio = text("aspect_ratio");
    c.joint = text("joint");
    return c;
  } catch (const TrajectoryError& e) {
    throw ConfigurationError(fmt::format(
        "{}: cannot read it as an H5MD trajectory of flocsim: {}; allowed: a trajectory written by "
        "flocsim run, or a configuration text file",
        path, e.what()));
  }
}

std::vector<std::string_view> tokens(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
    const std::size_t start = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t' && line[i] != '\r') ++i;
    if (i > start) out.push_back(line.substr(start, i - start));
  }
  return out;
}

bool parse_number(std::string_view t, double& x) {
  if (!t.empty() && t.front() == '+') t.remove_prefix(1);
  const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), x);
  return ec == std::errc() && end == t.data() + t.size();
}

bool parse_integer(std::string_view t, long long& x) {
  const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), x);
  return ec == std::errc() && end == t.data() + t.size();
}

ConfigurationFile read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  ConfigurationFile c;
  c.source = path;
  const std::string kSegmentLine =
      "a segment line 'fiber x y z qw qx qy qz' or 'fiber x y z px py pz'";
  std::vector<int> segments_of_fiber;
  bool have_box = false;
  std::string line;
  int line_number = 0;
  const auto fail = [&](const std::string& problem, const std::string& allowed) {
    throw ConfigurationError(
        fmt::format("{}:{}: {}; allowed: {}", path, line_number, problem, allowed));
  };
  while (std::getline(in, line)) {
    ++line_number;
    std::string_view view(line);
    if (const auto hash = view.find('#'); hash != std::string_view::npos) view = view.substr(0, hash);
    const auto t = tokens(view);
    if (t.empty()) continue;
    if (t[0] == "box") {
      double side = 0.0;
      if (have_box) fail("a second box line", "one 'box SIDE' line");
      if (t.size() != 2 || !parse_number(t[1], side) || !std::isfinite(side) || !(side > 0.0))
        fail(fmt::format("bad box line '{}'", std::string(view)), "'box SIDE', SIDE > 0 [b]");
      c.box_side = side;
      have_box = true;
      continue;
    }
    if (!have_box) fail("a segment before the box line", "'box SIDE' [b] first");
    if (t.size() != 7 && t.size() != 8)
      fail(fmt::format("{} fields", t.size()), kSegmentLine);
    long long fiber = 0;
    if (!parse_integer(t[0], fiber)) fail(fmt::format("fiber index '{}'", t[0]), kSegmentLine);
    const long long current = static_cast<long long>(segments_of_fiber.size()) - 1;
    if (fiber != current && fiber != current + 1)
      fail(fmt::format("fiber index {} after fiber {}", fiber, current),
           "fibers numbered 0, 1, 2, ... in order, each fiber's segments on consecutive lines");
    std::array<double, 7> v{};
    for (std::size_t k = 1; k < t.size(); ++k)
      if (!parse_number(t[k], v[k - 1]) || !std::isfinite(v[k - 1]))
        fail(fmt::format("field {} is '{}'", k + 1, t[k]), "finite numbers: " + kSegmentLine);
    const bool first_of_fiber = fiber == current + 1;
    const auto unit = [&](double norm, const char* what) {
      if (!(std::abs(norm - 1.0) <= kNormaliseTolerance))
        fail(fmt::format("the {} has length {:.6g}", what, norm),
             fmt::format("a unit {} (length within {:g} of 1)", what, kNormaliseTolerance));
      return std::abs(norm - 1.0) > kKeepTolerance;  // normalise?
    };
    Quat q;
    if (t.size() == 8) {
      q = Quat(v[3], v[4], v[5], v[6]);
      if (unit(q.norm(), "quaternion")) q.normalize();
    } else {
      Vec3 p(v[3], v[4], v[5]);
      if (unit(p.norm(), "axis")) p.normalize();
      // Parallel transport: the least rotation from the previous segment's axis (or from e3).
      const Quat previous = first_of_fiber ? Quat::Identity() : c.state.q.back();
      q = Quat::FromTwoVectors(axis(previous), p) * previous;
      q.normalize();
    }
    if (first_of_fiber) segments_of_fiber.push_back(0);
    ++segments_of_fiber.back();
    c.state.r.emplace_back(v[0], v[1], v[2]);
    c.state.q.push_back(q);
  }
  if (in.bad()) throw ConfigurationError(fmt::format("{}: cannot read the file", path));
  if (segments_of_fiber.empty())
    throw ConfigurationError(fmt::format(
        "{}: no segments; allowed: a 'box SIDE' line and one line per segment (format in "
        "src/io/configuration_file.h)",
        path));
  // Fibers of different lengths are a polydisperse configuration: resolve_initial_configuration()
  // takes it only for a scene whose [classes] have those lengths.
  c.state.set_fiber_lengths(segments_of_fiber);
  return c;
}

std::string scene_value(double v) { return fmt::format("{}", v); }

}  // namespace

ConfigurationFile read_configuration_file(const std::string& path, int frame) {
  if (!std::ifstream(path, std::ios::binary))
    throw ConfigurationError(fmt::format(
        "{}: cannot open the configuration file (initial.file); allowed: an existing H5MD "
        "trajectory or configuration text file, its path relative to the working directory",
        path));
  if (is_hdf5(path)) return read_h5md(path, frame);
  if (frame != -1)
    throw ConfigurationError(fmt::format(
        "{}: initial.frame = {}, but the file is configuration text, which holds one frame; "
        "allowed: initial.frame = -1, or an H5MD trajectory",
        path, frame));
  return read_text(path);
}

void write_configuration_text(std::ostream& out, const State& s, double box_side) {
  out << "# flocsim configuration: one line per segment, fiber x y z [b] and the unit quaternion "
         "w x y z\n";
  out << fmt::format("box {}\n", box_side);
  for (int i = 0; i < s.segments(); ++i) {
    const Vec3& r = s.r[i];
    const Quat& q = s.q[i];
    out << fmt::format("{} {} {} {} {} {} {} {}\n", s.fiber_of(i), r.x(), r.y(), r.z(), q.w(),
                       q.x(), q.y(), q.z());
  }
}

void apply_configuration_size(Scene& scene, int fibers, double box_side,
                              const std::string& source) {
  ModelSpec& m = scene.model;
  const double L = make_params(m).L;
  // zeta such that zeta * L is the side itself (make_params forms box_side = zeta L).
  double zeta = box_side / L;
  for (int k = 0; k < 4 && zeta * L != box_side; ++k)
    zeta = std::nextafter(zeta, zeta * L < box_side ? 2.0 * zeta : 0.0);
  const auto set_at = [&](const char* key) -> const std::string* {
    const auto it = scene.where_set.find(key);
    return it == scene.where_set.end() ? nullptr : &it->second;
  };
  const auto contradiction = [&](const std::string& where, const char* key,
                                 const std::string& value, const std::string& theirs) {
    throw ConfigurationError(fmt::format(
        "{}: {} = {} ({}) contradicts {}, which has {}; allowed: the configuration's value, or "
        "the key left out of the scene",
        source, key, value, where, source, theirs));
  };
  if (const auto* where = set_at("suspension.fibers"); where && m.fibers != 0 && m.fibers != fibers)
    contradiction(*where, "suspension.fibers", std::to_string(m.fibers),
                  fmt::format("{} fibers", fibers));
  if (const auto* where = set_at("suspension.box");
      where && !(std::abs(m.box * L - box_side) <= 1e-9 * box_side))
    contradiction(*where, "suspension.box", scene_value(m.box),
                  fmt::format("a box side of {:.9g} b = {:.9g} L", box_side, box_side / L));
  if (const auto* where = set_at("suspension.concentration");
      where && !set_at("suspension.fibers") &&
      std::round(m.concentration * zeta * zeta * zeta) != fibers)
    contradiction(*where, "suspension.concentration", scene_value(m.concentration),
                  fmt::format("{} fibers in a box of {:.6g} L, nL^3 = {:.6g}", fibers, zeta,
                              fibers / (zeta * zeta * zeta)));
  m.fibers = fibers;
  m.box = zeta;
  m.concentration = fibers / (zeta * zeta * zeta);
  // Now set, by the configuration: the scene written with the run shows them (format_scene).
  for (const char* key : {"suspension.fibers", "suspension.box", "suspension.concentration"})
    scene.where_set.try_emplace(key, source);
  try {
    make_params(m);
  } catch (const ParamError& e) {
    throw ConfigurationError(fmt::format("{}: with its {} fibers and box side {:.6g} b: {}",
                                         source, fibers, box_side, e.what()));
  }
}

State resolve_initial_configuration(Scene& scene) {
  const InitialConfig& init = scene.initial;
  switch (init.configuration) {
    case InitialKind::random:
      return random_suspension(make_params(scene.model), scene.model.seed);
    case InitialKind::star: {
      const std::string source = "initial.configuration = \"star\"";
      if (!scene.model.class_fraction.empty())
        throw ConfigurationError(source + ": the star is five fibers of [fiber]; allowed: a "
                                 "scene without [classes]");
      const double side = make_params(scene.model).box_side;
      apply_configuration_size(scene, kStarFibers, side, source);
      const Params P = make_params(scene.model);
      try {
        State s = star_floc(P, StarSpec{init.star_offset, init.star_gap});
        check_configuration(P, s);
        return s;
      } catch (const ConfigurationError& e) {
        throw ConfigurationError(fmt::format("{}: {}", source, e.what()));
      }
    }
    case InitialKind::file: {
      ConfigurationFile c = read_configuration_file(init.file, init.frame);
      const ModelSpec& m = scene.model;
      if (!c.aspect_ratio.empty() && c.aspect_ratio != fmt::format("{}", m.aspect_ratio))
        throw ConfigurationError(fmt::format(
            "{}: its fibers have fiber.aspect_ratio = {}, the scene {}; allowed: the same "
            "aspect ratio (the segment length l = r_p / N_seg must match)",
            c.source, c.aspect_ratio, m.aspect_ratio));
      if (!c.joint.empty() && c.joint != to_string(m.joint))
        throw ConfigurationError(fmt::format(
            "{}: its fibers have fiber.joint = \"{}\", the scene \"{}\"; allowed: the same joint",
            c.source, c.joint, to_string(m.joint)));
      if (m.class_fraction.empty() && !c.state.uniform()) {
        int odd = 0;  // the first fiber whose length differs from the first's
        while (c.state.segments_of(odd) == c.state.segments_of(0)) ++odd;
        throw ConfigurationError(fmt::format(
            "{}: fiber {} has {} segments where fiber 0 has {}, and the scene has no [classes]; "
            "allowed: every fiber of fiber.segments = {} segments, or [classes] with the "
            "file's lengths in class order",
            c.source, odd, c.state.segments_of(odd), c.state.segments_of(0), m.segments));
      }
      if (m.class_fraction.empty() && c.state.segments_per_fiber != m.segments)
        throw ConfigurationError(fmt::format(
            "{}: fibers of {} segments, the scene has fiber.segments = {}; allowed: the same "
            "number of segments per fiber",
            c.source, c.state.segments_per_fiber, m.segments));
      apply_configuration_size(scene, c.state.fibers(), c.box_side, c.source);
      const Params P = make_params(scene.model);
      try {
        check_configuration(P, c.state);
      } catch (const ConfigurationError& e) {
        throw ConfigurationError(fmt::format("{}: {}", c.source, e.what()));
      }
      return std::move(c.state);
    }
  }
  throw ConfigurationError("unknown initial.configuration");
}

}  // namespace flocsim
