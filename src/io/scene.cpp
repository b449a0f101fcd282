#include "io/scene.h"

#include <fmt/format.h>
#include <toml++/toml.h>

#include <algorithm>
#include <climits>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <type_traits>
#include <sstream>
#include <utility>

namespace flocsim {

namespace {

std::string compose_message(const std::string& where, const std::string& key,
                            const std::string& value, const std::string& problem,
                            const std::string& allowed) {
  std::string m = where;
  if (!key.empty()) m += ": " + key + (value.empty() ? "" : " = " + value);
  if (!problem.empty()) m += ": " + problem;
  if (!allowed.empty()) m += "; allowed: " + allowed;
  return m;
}

}  // namespace

SceneError::SceneError(std::string where, std::string key, std::string value, std::string problem,
                       std::string allowed)
    : std::runtime_error(compose_message(where, key, value, problem, allowed)),
      where_(std::move(where)),
      key_(std::move(key)),
      value_(std::move(value)),
      problem_(std::move(problem)),
      allowed_(std::move(allowed)) {}

std::string_view to_string(SnapshotPolicy p) {
  switch (p) {
    case SnapshotPolicy::none:
      return "none";
    case SnapshotPolicy::last:
      return "last";
    case SnapshotPolicy::all:
      return "all";
  }
  return "?";
}

std::string_view to_string(View v) {
  switch (v) {
    case View::iso:
      return "iso";
    case View::flow_gradient:
      return "flow-gradient";
    case View::flow_vorticity:
      return "flow-vorticity";
  }
  return "?";
}

std::string_view to_string(ColorBy c) {
  switch (c) {
    case ColorBy::fiber:
      return "fiber";
    case ColorBy::floc:
      return "floc";
    case ColorBy::single:
      return "single";
    case ColorBy::by_class:
      return "class";
  }
  return "?";
}

std::string_view to_string(JointType j) {
  return j == JointType::pin ? "pin" : "ball";
}
std::string_view to_string(Integrator i) {
  return i == Integrator::heun ? "heun" : "euler";
}
std::string_view to_string(Bending b) {
  return b == Bending::explicit_ ? "explicit" : "implicit";
}
std::string_view to_string(KineticLaw k) {
  return k == KineticLaw::no_reversal ? "no_reversal" : "eq7";
}
std::string_view to_string(InitialKind k) {
  switch (k) {
    case InitialKind::random:
      return "random";
    case InitialKind::star:
      return "star";
    case InitialKind::file:
      return "file";
  }
  return "?";
}

namespace {

// ---------------------------------------------------------------------------------------------
// Formatting values as TOML text (for messages and for format_scene).

std::string quote(std::string_view s) {
  std::string out = "\"";
  for (const char c : s) {
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\t':
        out += "\\t";
        break;
      case '\r':
        out += "\\r";
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          out += fmt::format("\\u{:04X}", static_cast<unsigned>(c));
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

// Shortest text that reads back to the same double, always a TOML float.
std::string float_text(double v) {
  std::string s = fmt::format("{}", v);
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";  // n: inf, nan
  return s;
}

std::string node_text(const toml::node& n) {
  if (const auto* s = n.as_string()) return quote(s->get());
  if (const auto* f = n.as_floating_point()) return float_text(f->get());
  if (n.is_table()) return "{ table }";
  std::ostringstream os;
  n.visit([&](const auto& x) { os << x; });
  return os.str();
}

std::string_view type_name(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::string:
      return "a string";
    case toml::node_type::integer:
      return "an integer";
    case toml::node_type::floating_point:
      return "a float";
    case toml::node_type::boolean:
      return "a boolean";
    case toml::node_type::table:
      return "a table";
    case toml::node_type::array:
      return "an array";
    case toml::node_type::date:
    case toml::node_type::time:
    case toml::node_type::date_time:
      return "a date/time";
    case toml::node_type::none:
      break;
  }
  return "nothing";
}

// ---------------------------------------------------------------------------------------------
// The key schema: one entry per scene key, in the order format_scene() prints them.

struct KeyContext {
  std::string where;  // "file:line" or "--set section.key=value"
  std::string key;    // "section.key"
};

[[noreturn]] void wrong_type(const KeyContext& at, const toml::node& v,
                             const std::string& allowed) {
  throw SceneError(at.where, at.key, node_text(v), fmt::format("wrong type ({})", type_name(v)),
                   allowed);
}

[[noreturn]] void out_of_range(const KeyContext& at, const std::string& value,
                               const std::string& allowed) {
  throw SceneError(at.where, at.key, value, "out of range", allowed);
}

struct KeyDef {
  std::string section;  // "" = top level
  std::string name;
  std::string doc;  // comment printed above the key by format_scene()
  std::function<void(Scene&, const toml::node&, const KeyContext&)> read;
  std::function<std::optional<std::string>(const Scene&)>
      show;  // nullopt: unset, printed commented

  std::string full() const { return section.empty() ? name : section + "." + name; }
};

// `in_range` null: the range is make_params()'s business (model keys).
template <class Field>
KeyDef number_key(std::string section, std::string name, std::string doc, Field field,
                  std::function<bool(double)> in_range = nullptr,
                  std::string allowed = "a number") {
  KeyDef k{std::move(section), std::move(name), std::move(doc), {}, {}};
  k.read = [field, in_range, allowed](Scene& s, const toml::node& v, const KeyContext& at) {
    double x = 0.0;
    if (const auto* i = v.as_integer()) {
      x = static_cast<double>(i->get());
    } else if (const auto* f = v.as_floating_point()) {
      x = f->get();
    } else {
      wrong_type(at, v, allowed);
    }
    if (in_range && !in_range(x)) out_of_range(at, node_text(v), allowed);
    field(s) = x;
  };
  k.show = [field](const Scene& s) -> std::optional<std::string> { return float_text(field(s)); };
  return k;
}

template <class Field>
KeyDef integer_key(std::string section, std::string name, std::string doc, Field field,
                   std::function<bool(long long)> in_range = nullptr,
                   std::string allowed = "an integer") {
  KeyDef k{std::move(section), std::move(name), std::move(doc), {}, {}};
  k.read = [field, in_range, allowed](Scene& s, const toml::node& v, const KeyContext& at) {
    const auto* i = v.as_integer();
    if (!i) wrong_type(at, v, allowed);
    const long long x = i->get();
    if (x < INT_MIN || x > INT_MAX || (in_range && !in_range(x))) {
      out_of_range(at, node_text(v), allowed);
    }
    field(s) = static_cast<int>(x);
  };
  k.show = [field](const Scene& s) -> std::optional<std::string> {
    return std::to_string(field(s));
  };
  return k;
}

template <class Field>
KeyDef string_key(std::string section, std::string name, std::string doc, Field field) {
  KeyDef k{std::move(section), std::move(name), std::move(doc), {}, {}};
  k.read = [field](Scene& s, const toml::node& v, const KeyContext& at) {
    const auto* str = v.as_string();
    if (!str) wrong_type(at, v, "a string");
    field(s) = str->get();
  };
  k.show = [field](const Scene& s) -> std::optional<std::string> { return quote(field(s)); };
  return k;
}

// A list of numbers (integers accepted), e.g. [0.5, 0.5]; an empty list is allowed.
template <class T, class Field>
KeyDef list_key(std::string section, std::string name, std::string doc, Field field) {
  const std::string allowed =
      std::is_integral_v<T> ? "a list of integers, e.g. [3, 7]" : "a list of numbers, e.g. [0.5, 0.5]";
  KeyDef k{std::move(section), std::move(name), std::move(doc), {}, {}};
  k.read = [field, allowed](Scene& s, const toml::node& v, const KeyContext& at) {
    const auto* array = v.as_array();
    if (!array) wrong_type(at, v, allowed);
    std::vector<T> values;
    for (const toml::node& element : *array) {
      if (const auto* i = element.as_integer()) {
        const long long x = i->get();
        if constexpr (std::is_integral_v<T>) {
          if (x < INT_MIN || x > INT_MAX) out_of_range(at, node_text(v), allowed);
        }
        values.push_back(static_cast<T>(x));
      } else if (const auto* f = element.as_floating_point(); f && !std::is_integral_v<T>) {
        values.push_back(static_cast<T>(f->get()));
      } else {
        wrong_type(at, v, allowed);
      }
    }
    field(s) = std::move(values);
  };
  k.show = [field](const Scene& s) -> std::optional<std::string> {
    std::string out = "[";
    const auto& values = field(s);
    for (std::size_t i = 0; i < values.size(); ++i) {
      if constexpr (std::is_integral_v<T>) {
        out += (i ? ", " : "") + std::to_string(values[i]);
      } else {
        out += (i ? ", " : "") + float_text(values[i]);
      }
    }
    return out + "]";
  };
  return k;
}

template <class E>
using Choices = std::vector<std::pair<std::string, E>>;

template <class E>
std::string choice_list(const Choices<E>& choices) {
  std::string s = "one of ";
  for (std::size_t i = 0; i < choices.size(); ++i) {
    s += (i == 0 ? "" : ", ") + quote(choices[i].first);
  }
  return s;
}

template <class E, class Field>
KeyDef choice_key(std::string section, std::string name, std::string doc, Field field,
                  Choices<E> choices) {
  KeyDef k{std::move(section), std::move(name), std::move(doc), {}, {}};
  k.read = [field, choices](Scene& s, const toml::node& v, const KeyContext& at) {
    const auto* str = v.as_string();
    if (!str) wrong_type(at, v, choice_list(choices));
    for (const auto& [text, value] : choices) {
      if (text == str->get()) {
        field(s) = value;
        return;
      }
    }
    out_of_range(at, node_text(v), choice_list(choices));
  };
  k.show = [field, choices](const Scene& s) -> std::optional<std::string> {
    for (const auto& [text, value] : choices) {
      if (value == field(s)) return quote(text);
    }
    return std::nullopt;
  };
  return k;
}

bool positive(double x) {
  return std::isfinite(x) && x > 0.0;
}

const std::vector<KeyDef>& schema() {
  static const std::vector<KeyDef> keys = [] {
    std::vector<KeyDef> k;
    {
      // The name is the default trajectory path, <name>.h5 in the working directory: a plain
      // file name, so that a scene cannot send its output elsewhere (../x, /etc/x) or to ".h5".
      KeyDef name{"", "name", "Name of the case (default: the file's stem).", {}, {}};
      name.read = [](Scene& s, const toml::node& v, const KeyContext& at) {
        const std::string allowed =
            "a file name: not empty, not \".\" or \"..\", without / \\ or control characters";
        const auto* str = v.as_string();
        if (!str) wrong_type(at, v, allowed);
        const std::string& n = str->get();
        const bool plain = std::none_of(n.begin(), n.end(), [](char c) {
          return c == '/' || c == '\\' || static_cast<unsigned char>(c) < 0x20 || c == 0x7f;
        });
        if (n.empty() || n == "." || n == ".." || !plain) out_of_range(at, node_text(v), allowed);
        s.name = n;
      };
      name.show = [](const Scene& s) -> std::optional<std::string> { return quote(s.name); };
      k.push_back(std::move(name));
    }
    k.push_back(string_key(
        "", "description", "One line on what the case shows.",
        [](auto& s) -> auto& { return s.description; }));

    k.push_back(integer_key(
        "fiber", "segments", "N_seg: segments per fiber (1 = rigid fiber).",
        [](auto& s) -> auto& { return s.model.segments; }));
    k.push_back(number_key(
        "fiber", "aspect_ratio",
        "r_p = L/d. Segment half-length l = r_p/N_seg [b], fiber length "
        "L = 2 l N_seg [b].",
        [](auto& s) -> auto& { return s.model.aspect_ratio; }));
    k.push_back(number_key(
        "fiber", "stiffness",
        "S_eff = E_Y I/(eta0 gammadot L^4); EI = S_eff L^4, kappa_b = EI/(2l). "
        "The easy axis when anisotropic.",
        [](auto& s) -> auto& { return s.model.stiffness; }));
    k.push_back(number_key(
        "fiber", "stiffness_hard",
        "(S_eff)_hard for anisotropic bending (paper Sec. 3.6); 0 = isotropic.",
        [](auto& s) -> auto& { return s.model.stiffness_hard; }));
    k.push_back(number_key(
        "fiber", "twist_ratio", "kappa_t / (kappa_b)_easy.",
        [](auto& s) -> auto& { return s.model.twist_ratio; }));
    k.push_back(number_key(
        "fiber", "theta_eq", "Equilibrium bend angle at every joint [rad].",
        [](auto& s) -> auto& { return s.model.theta_eq; }));
    k.push_back(number_key(
        "fiber", "phi_eq", "Equilibrium twist angle at every joint [rad]; 0 = planar shapes.",
        [](auto& s) -> auto& { return s.model.phi_eq; }));
    k.push_back(choice_key(
        "fiber", "joint", "\"ball\" (ball and socket) or \"pin\" (hinge, paper Eq. 4).",
        [](auto& s) -> auto& { return s.model.joint; },
        Choices<JointType>{{"ball", JointType::ball}, {"pin", JointType::pin}}));
    k.push_back(number_key(
        "fiber", "equivalent_aspect_ratio",
        "r_e of each segment's hydrodynamic spheroid; 0 = 0.7 r_p/N_seg "
        "(paper).",
        [](auto& s) -> auto& { return s.model.equivalent_aspect_ratio; }));

    k.push_back(list_key<double>(
        "classes", "fraction",
        "A polydisperse suspension: classes of fibers, each this share of N_fib (at least two, "
        "summing to 1; counts by largest remainders, fibers in class order). [] = every fiber "
        "as [fiber]. L (of nL^3 and the box) is then the number-mean length.",
        [](auto& s) -> auto& { return s.model.class_fraction; }));
    k.push_back(list_key<int>(
        "classes", "segments",
        "N_seg of each class, at [fiber]'s segment length 2l = L/N_seg; [] = fiber.segments.",
        [](auto& s) -> auto& { return s.model.class_segments; }));
    k.push_back(list_key<double>(
        "classes", "stiffness",
        "S_eff of each class by its own length; [] = [fiber]'s E_Y I (the same material) for "
        "every class.",
        [](auto& s) -> auto& { return s.model.class_stiffness; }));
    k.push_back(list_key<double>(
        "classes", "theta_eq", "theta_eq of each class [rad]; [] = fiber.theta_eq.",
        [](auto& s) -> auto& { return s.model.class_theta_eq; }));
    k.push_back(list_key<double>(
        "classes", "phi_eq", "phi_eq of each class [rad]; [] = fiber.phi_eq.",
        [](auto& s) -> auto& { return s.model.class_phi_eq; }));

    k.push_back(number_key(
        "suspension", "concentration", "nL^3, with n = N_fib / V.",
        [](auto& s) -> auto& { return s.model.concentration; }));
    k.push_back(number_key(
        "suspension", "box", "zeta = box side / L (paper: 1.5..4); N_fib = round(nL^3 zeta^3).",
        [](auto& s) -> auto& { return s.model.box; }));
    k.push_back(integer_key(
        "suspension", "fibers",
        "N_fib fixed, overriding the concentration; 0 = from concentration.",
        [](auto& s) -> auto& { return s.model.fibers; }));

    k.push_back(number_key(
        "contact", "mu_stat",
        "Coulomb static friction coefficient; inf = contacts never slide (the paper's mu -> "
        "infinity).",
        [](auto& s) -> auto& { return s.model.mu_stat; }));
    k.push_back(number_key(
        "contact", "mu_kin", "Coulomb kinetic friction coefficient.",
        [](auto& s) -> auto& { return s.model.mu_kin; }));
    k.push_back(choice_key(
        "contact", "kinetic_law",
        "What a sliding contact carries when mu_kin |F_N| exceeds the force that held it stuck "
        "(only where mu_kin > mu_stat): \"eq7\" (mu_kin |F_N| along the impending slip, as Eq. 7 "
        "reads; the slip reverses within the step and the friction does work on the pair) or "
        "\"no_reversal\" (capped at the holding force: the contact holds, as if mu_stat were "
        "mu_kin). The same for mu_kin <= mu_stat.",
        [](auto& s) -> auto& { return s.model.kinetic_law; },
        Choices<KineticLaw>{{"eq7", KineticLaw::eq7}, {"no_reversal", KineticLaw::no_reversal}}));
    k.push_back(number_key(
        "contact", "repulsion", "F/(6 pi eta0 l b gammadot): magnitude of the normal repulsion.",
        [](auto& s) -> auto& { return s.model.repulsion; }));
    k.push_back(number_key(
        "contact", "decay", "a b: decay rate of the repulsion with the gap.",
        [](auto& s) -> auto& { return s.model.decay; }));
    k.push_back(number_key(
        "contact", "range", "h_c/b: segments are in contact when their surface gap h < range b.",
        [](auto& s) -> auto& { return s.model.range; }));
    k.push_back(number_key(
        "contact", "attraction", "A_N: magnitude of the attraction (Sec. 3.5).",
        [](auto& s) -> auto& { return s.model.attraction; }));
    k.push_back(number_key(
        "contact", "attraction_decay", "a_A b^2: decay of the attraction.",
        [](auto& s) -> auto& { return s.model.attraction_decay; }));

    k.push_back(number_key(
        "run", "dt", "gammadot dt: time step [strain].",
        [](auto& s) -> auto& { return s.model.dt; }));
    k.push_back(number_key(
        "run", "strain", "gamma: total strain of the run.",
        [](auto& s) -> auto& { return s.model.strain; }));
    k.push_back(choice_key(
        "run", "flow",
        "\"shear\" (simple shear) or \"quiescent\" (no ambient flow: a plain "
        "periodic box, for relaxation studies).",
        [](auto& s) -> auto& { return s.model.shear_rate; },
        Choices<double>{{"shear", 1.0}, {"quiescent", 0.0}}));
    k.push_back(number_key(
        "run", "frame_every", "Strain between trajectory frames.",
        [](auto& s) -> auto& { return s.run.frame_every; }, positive, "a strain > 0"));
    k.push_back(number_key(
        "run", "checkpoint_every",
        "Strain between checkpoints (the points `run --resume` restarts from).",
        [](auto& s) -> auto& { return s.run.checkpoint_every; }, positive, "a strain > 0"));
    k.push_back(integer_key(
        "run", "threads", "Worker threads.", [](auto& s) -> auto& { return s.run.threads; },
        [](long long n) { return n >= 1 && n <= 1024; }, "an integer in [1, 1024]"));
    k.push_back(choice_key(
        "run", "integrator", "\"euler\" (forward Euler) or \"heun\" (2nd-order explicit).",
        [](auto& s) -> auto& { return s.model.integrator; },
        Choices<Integrator>{{"euler", Integrator::euler}, {"heun", Integrator::heun}}));
    k.push_back(choice_key(
        "run", "bending",
        "\"implicit\" (joint torques linearly implicit: stable at any stiffness) or "
        "\"explicit\" (the paper's explicit torques: gammadot dt must shrink as 1/S_eff).",
        [](auto& s) -> auto& { return s.model.bending; },
        Choices<Bending>{{"implicit", Bending::implicit}, {"explicit", Bending::explicit_}}));
    {
      KeyDef seed{"run", "seed", "Seed of the random initial configuration.", {}, {}};
      seed.read = [](Scene& s, const toml::node& v, const KeyContext& at) {
        const auto* i = v.as_integer();
        if (!i) wrong_type(at, v, "an integer >= 0");
        if (i->get() < 0) out_of_range(at, node_text(v), "an integer >= 0");
        s.model.seed = static_cast<std::uint64_t>(i->get());
      };
      seed.show = [](const Scene& s) -> std::optional<std::string> {
        return std::to_string(s.model.seed);
      };
      k.push_back(std::move(seed));
    }
    k.push_back(number_key(
        "run", "drift_beta",
        "Fraction of a constraint violation removed per step (drift correction).",
        [](auto& s) -> auto& { return s.model.drift_beta; }));
    k.push_back(number_key(
        "run", "max_approach",
        "Largest closing of a contact gap in one step, as a fraction of h_c: a step whose "
        "solved velocities would close a pair by more is taken as n equal substeps (at most "
        "16); 0 = never.",
        [](auto& s) -> auto& { return s.model.max_approach; }));

    k.push_back(choice_key(
        "initial", "configuration",
        "First frame: \"random\" (fibers at their equilibrium shape at random, N_fib from "
        "[suspension]), \"star\" (the five interwoven straight fibers of the paper's Fig. 5, "
        "centred in the box in the flow-gradient plane; N_fib = 5, box from suspension.box) or "
        "\"file\" (the fibers of initial.file; N_fib and the box side are the file's).",
        [](auto& s) -> auto& { return s.initial.configuration; },
        Choices<InitialKind>{{"random", InitialKind::random},
                             {"star", InitialKind::star},
                             {"file", InitialKind::file}}));
    k.push_back(string_key(
        "initial", "file",
        "With configuration = \"file\": an H5MD trajectory of flocsim (an HDF5 file; one frame "
        "of it, at a whole strain) or a configuration text file (any other file; its format "
        "closes `flocsim run --help`), relative to the working directory (a sweep runs each point "
        "in its own directory: give an absolute path there). Its N_seg, segment length, joints "
        "and box must agree with the scene.",
        [](auto& s) -> auto& { return s.initial.file; }));
    k.push_back(integer_key(
        "initial", "frame",
        "Frame of the H5MD file: 0, 1, ... from the first, -1 the last, -2 the one before...",
        [](auto& s) -> auto& { return s.initial.frame; }));
    k.push_back(number_key(
        "initial", "star_offset",
        "Star: distance of each fiber's axis from the star's centre [L]; the outer crossings "
        "lie 3.08 star_offset L from a fiber's middle: at most ~0.14 for N_seg 7 (half a segment "
        "inside the ends).",
        [](auto& s) -> auto& { return s.initial.star_offset; }, positive, "a number > 0 [L]"));
    k.push_back(number_key(
        "initial", "star_gap",
        "Star: surface gap h at every crossing [b], in [0, contact.range) so that each crossing "
        "starts as a contact.",
        [](auto& s) -> auto& { return s.initial.star_gap; },
        [](double x) { return std::isfinite(x) && x >= 0.0; }, "a number in [0, contact.range)"));

    {
      KeyDef from{"analysis",
                  "from_strain",
                  "Start of the steady-state averaging window [strain]; unset = the last third "
                  "(2/3 of run.strain).",
                  {},
                  {}};
      from.read = [](Scene& s, const toml::node& v, const KeyContext& at) {
        const std::string allowed = "a strain in [0, run.strain]";
        double x = 0.0;
        if (const auto* i = v.as_integer()) {
          x = static_cast<double>(i->get());
        } else if (const auto* f = v.as_floating_point()) {
          x = f->get();
        } else {
          wrong_type(at, v, allowed);
        }
        if (!(std::isfinite(x) && x >= 0.0)) out_of_range(at, node_text(v), allowed);
        s.analysis.from_strain = x;
      };
      from.show = [](const Scene& s) -> std::optional<std::string> {
        if (!s.analysis.from_strain) return std::nullopt;
        return float_text(*s.analysis.from_strain);
      };
      k.push_back(std::move(from));
    }
    k.push_back(number_key(
        "analysis", "bin_width", "Width of the g(r) bins [L].",
        [](auto& s) -> auto& { return s.analysis.bin_width; }, positive,
        "a number > 0 (units of L)"));
    k.push_back(number_key(
        "analysis", "g_threshold", "The suspension is flocculated when g(0.01 L) >= g_threshold.",
        [](auto& s) -> auto& { return s.analysis.g_threshold; }, positive, "a number > 0"));

    k.push_back(choice_key(
        "render", "snapshots",
        "PNGs drawn after a run: \"none\", the \"last\" frame, or \"all\" frames.",
        [](auto& s) -> auto& { return s.render.snapshots; },
        Choices<SnapshotPolicy>{{"none", SnapshotPolicy::none},
                                {"last", SnapshotPolicy::last},
                                {"all", SnapshotPolicy::all}}));
    k.push_back(choice_key(
        "render", "view",
        "\"iso\" (perspective corner), \"flow-gradient\" (looking along -y) "
        "or \"flow-vorticity\" (looking along -z).",
        [](auto& s) -> auto& { return s.render.view; },
        Choices<View>{{"iso", View::iso},
                      {"flow-gradient", View::flow_gradient},
                      {"flow-vorticity", View::flow_vorticity}}));
    k.push_back(choice_key(
        "render", "color",
        "Colour per \"fiber\", per \"floc\" (contact cluster), \"single\", or per \"class\" of "
        "a polydisperse run.",
        [](auto& s) -> auto& { return s.render.color; },
        Choices<ColorBy>{{"fiber", ColorBy::fiber},
                         {"floc", ColorBy::floc},
                         {"single", ColorBy::single},
                         {"class", ColorBy::by_class}}));
    // The sizes `flocsim render --size` draws (render_command.cpp), so that a run never fails
    // at its end for a size the renderer refuses: an 8192^2 snapshot already takes 3.3 GB and
    // half a minute on llvmpipe (measured), its 4x multisampled targets 2 GiB of them.
    const auto pixels = [](long long n) { return n >= 16 && n <= 8192; };
    k.push_back(integer_key(
        "render", "width", "Image width [pixels].", [](auto& s) -> auto& { return s.render.width; },
        pixels, "an integer in [16, 8192]"));
    k.push_back(integer_key(
        "render", "height", "Image height [pixels].",
        [](auto& s) -> auto& { return s.render.height; }, pixels, "an integer in [16, 8192]"));
    k.push_back(string_key(
        "render", "out_dir",
        "Directory for the PNGs; empty = beside the trajectory, named after it.",
        [](auto& s) -> auto& { return s.render.out_dir; }));
    return k;
  }();
  return keys;
}

const std::vector<std::string>& section_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const KeyDef& k : schema()) {
      if (!k.section.empty() && std::find(n.begin(), n.end(), k.section) == n.end()) {
        n.push_back(k.section);
      }
    }
    return n;
  }();
  return names;
}

const KeyDef* find_key(std::string_view section, std::string_view name) {
  for (const KeyDef& k : schema()) {
    if (k.section == section && k.name == name) return &k;
  }
  return nullptr;
}

bool is_section(std::string_view name) {
  const auto& s = section_names();
  return std::find(s.begin(), s.end(), name) != s.end();
}

std::string keys_of(std::string_view section) {
  std::string list;
  for (const KeyDef& k : schema()) {
    if (k.section != section) continue;
    list += (list.empty() ? "" : ", ") + k.name;
  }
  return list;
}

std::string sections_list() {
  std::string list;
  for (const auto& s : section_names()) list += (list.empty() ? "[" : ", [") + s + "]";
  return list;
}

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

// "unknown key", with a suggestion when a close or identical name exists elsewhere.
std::string unknown_key_problem(std::string_view section, std::string_view name) {
  const KeyDef* best = nullptr;
  std::size_t best_distance = 3;  // suggest only near misses
  for (const KeyDef& k : schema()) {
    std::size_t d = edit_distance(name, k.name);
    if (k.section != section) d += (d == 0 ? 1 : 2);  // same name in another section: a near miss
    if (d < best_distance) {
      best_distance = d;
      best = &k;
    }
  }
  if (!best) return "unknown key";
  return fmt::format("unknown key (did you mean {}?)", best->full());
}

// ---------------------------------------------------------------------------------------------
// Reading a document.

constexpr std::string_view kOverrideSyntax =
    "section.key=value, the value in TOML syntax (a bare word is a string)";

bool is_bare_key(std::string_view s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
           c == '-';
  });
}

std::string trim(std::string_view s) {
  const auto first = s.find_first_not_of(" \t");
  if (first == std::string_view::npos) return {};
  const auto last = s.find_last_not_of(" \t");
  return std::string(s.substr(first, last - first + 1));
}

// The value of an override as a TOML node: a TOML value if it parses as one, else a string.
toml::table parse_override_value(const std::string& text) {
  try {
    toml::table t = toml::parse("v = " + text, std::string_view("--set"));
    if (t.size() == 1 && t.contains("v")) return t;
  } catch (const toml::parse_error&) {
    // Not a TOML value: a bare word, taken as a string below.
  }
  toml::table t;
  t.insert_or_assign("v", text);
  return t;
}

struct Entry {
  std::string section;  // "" = top level
  std::string name;
  const toml::node* value;
  std::string where;
  std::uint64_t order;  // file line; overrides come after the file, in their order
};

std::string line_of(std::string_view source, const toml::source_region& region) {
  if (region.begin.line == 0) return std::string(source);
  return fmt::format("{}:{}", source, region.begin.line);
}

// Where an override set a key: the "--set ..." text and its position among the overrides.
struct OverrideOrigin {
  std::string where;
  std::uint32_t order;
};

void apply_overrides(toml::table& doc, const std::vector<std::string>& overrides,
                     std::map<std::string, OverrideOrigin>& override_origin) {
  for (std::uint32_t index = 0; index < overrides.size(); ++index) {
    const std::string& o = overrides[index];
    const std::string where = "--set " + o;
    const auto eq = o.find('=');
    if (eq == std::string::npos) {
      throw SceneError(where, "", "", "bad override syntax (no '=')", std::string(kOverrideSyntax));
    }
    const std::string path = trim(std::string_view(o).substr(0, eq));
    const std::string value_text = trim(std::string_view(o).substr(eq + 1));
    const auto dot = path.find('.');
    const std::string section = dot == std::string::npos ? "" : path.substr(0, dot);
    const std::string name = dot == std::string::npos ? path : path.substr(dot + 1);
    if ((dot != std::string::npos && !is_bare_key(section)) || !is_bare_key(name)) {
      throw SceneError(where, path, value_text, "bad override syntax (key is not section.key)",
                       std::string(kOverrideSyntax));
    }
    if (value_text.empty()) {
      throw SceneError(where, path, "", "bad override syntax (no value)",
                       std::string(kOverrideSyntax));
    }
    toml::table parsed = parse_override_value(value_text);
    toml::table* target = &doc;
    if (!section.empty()) {
      if (!doc.contains(section)) {
        doc.insert_or_assign(section, toml::table{});
        override_origin[section] = {where, index};  // an unknown section is reported here
      }
      target = doc[section].as_table();
      if (!target) {
        throw SceneError(where, section, node_text(*doc.get(section)),
                         "cannot override a key inside a non-table value",
                         "a table [" + section + "]");
      }
    }
    target->insert_or_assign(name, std::move(*parsed.get("v")));
    override_origin[path] = {where, index};
  }
}

std::vector<Entry> collect_entries(const toml::table& doc, std::string_view source,
                                   const std::map<std::string, OverrideOrigin>& override_origin) {
  std::vector<Entry> entries;
  const auto add = [&](std::string section, const toml::key& key, const toml::node& value) {
    const std::string full =
        section.empty() ? std::string(key.str()) : section + "." + std::string(key.str());
    Entry e{std::move(section), std::string(key.str()), &value, line_of(source, key.source()),
            key.source().begin.line};
    if (const auto it = override_origin.find(full); it != override_origin.end()) {
      e.where = it->second.where;
      e.order = (std::uint64_t{1} << 32) + it->second.order;
    }
    entries.push_back(std::move(e));
  };
  for (const auto& [key, value] : doc) {
    const auto* table = value.as_table();
    if (table && is_section(key.str())) {
      for (const auto& [inner_key, inner_value] : *table)
        add(std::string(key.str()), inner_key, inner_value);
    } else {
      add("", key, value);  // a top-level key, an unknown section or a section of the wrong type
    }
  }
  std::stable_sort(entries.begin(), entries.end(),
                   [](const Entry& a, const Entry& b) { return a.order < b.order; });
  return entries;
}

void read_entry(const Entry& e, Scene& scene) {
  const std::string full = e.section.empty() ? e.name : e.section + "." + e.name;
  const KeyContext at{e.where, full};
  if (e.section.empty()) {
    if (is_section(e.name)) {
      throw SceneError(e.where, full, node_text(*e.value),
                       fmt::format("wrong type ({})", type_name(*e.value)),
                       "a table [" + e.name + "]");
    }
    if (e.value->is_table()) {
      throw SceneError(e.where, "[" + e.name + "]", "", "unknown section",
                       sections_list() + ", and the top-level keys " + keys_of(""));
    }
  }
  const KeyDef* def = find_key(e.section, e.name);
  if (!def) {
    const std::string allowed =
        e.section.empty() ? "top-level keys " + keys_of("") + ", sections " + sections_list()
                          : "keys of [" + e.section + "]: " + keys_of(e.section);
    throw SceneError(e.where, full, node_text(*e.value), unknown_key_problem(e.section, e.name),
                     allowed);
  }
  def->read(scene, *e.value, at);
}

// Checks that involve more than one key, after make_params() accepted the model.
void check_consistency(const Scene& s, const std::map<std::string, std::string>& where_of,
                       const std::string& source) {
  const auto where = [&](const std::string& key) {
    const auto it = where_of.find(key);
    return it != where_of.end() ? it->second : source + " (default)";
  };
  if (s.analysis.from_strain && *s.analysis.from_strain > s.model.strain) {
    throw SceneError(where("analysis.from_strain"), "analysis.from_strain",
                     float_text(*s.analysis.from_strain), "out of range",
                     fmt::format("a strain in [0, run.strain = {}]", float_text(s.model.strain)));
  }
  // Frames and checkpoints are counted in whole steps (run_command.cpp), at least one: an
  // interval of more than kMaxRunSteps steps cannot be counted. (One shorter than a step means
  // every step, so that a larger --set run.dt keeps the scene's intervals valid.)
  for (const auto& [key, every] : {std::pair{"run.frame_every", s.run.frame_every},
                                   std::pair{"run.checkpoint_every", s.run.checkpoint_every}}) {
    if (!(every / s.model.dt <= kMaxRunSteps)) {
      throw SceneError(where(key), key, float_text(every), "out of range",
                       fmt::format("a strain in (0, {:g} run.dt = {:g}]", kMaxRunSteps,
                                   kMaxRunSteps * s.model.dt));
    }
  }
  // [initial]: a file only with configuration = "file", and the star's crossings in contact.
  const InitialConfig& init = s.initial;
  if (init.configuration == InitialKind::file && init.file.empty()) {
    throw SceneError(where("initial.file"), "initial.file", quote(init.file),
                     "no file given for initial.configuration = \"file\"",
                     "the path of an H5MD trajectory or a configuration text file");
  }
  if (init.configuration != InitialKind::file && !init.file.empty()) {
    throw SceneError(where("initial.file"), "initial.file", quote(init.file),
                     fmt::format("a file is given but initial.configuration = {}",
                                 quote(to_string(init.configuration))),
                     "initial.configuration = \"file\" with a file, or no initial.file");
  }
  if (init.configuration == InitialKind::star && !(init.star_gap < s.model.range)) {
    throw SceneError(where("initial.star_gap"), "initial.star_gap", float_text(init.star_gap),
                     "out of range: the crossings would not start as contacts",
                     fmt::format("a gap in [0, contact.range = {}) [b]", float_text(s.model.range)));
  }
  if (init.configuration == InitialKind::star && !s.model.class_fraction.empty()) {
    throw SceneError(where("classes.fraction"), "classes.fraction", "[...]",
                     "the star (initial.configuration = \"star\") is five fibers of [fiber]",
                     "classes.fraction = [] with the star");
  }
  const double half_box = 0.5 * s.model.box;  // [L]
  if (s.analysis.bin_width > half_box) {
    throw SceneError(
        where("analysis.bin_width"), "analysis.bin_width", float_text(s.analysis.bin_width),
        "out of range",
        fmt::format("a number in (0, suspension.box / 2 = {}] (units of L)", float_text(half_box)));
  }
}

}  // namespace

Scene parse_scene(std::string_view text, std::string_view source_name,
                  const std::vector<std::string>& overrides) {
  const std::string source(source_name);
  Scene scene;
  scene.text = std::string(text);
  scene.overrides = overrides;
  scene.name = std::filesystem::path(source).stem().string();

  toml::table doc;
  try {
    doc = toml::parse(text, source_name);
  } catch (const toml::parse_error& e) {
    throw SceneError(
        fmt::format("{}:{}:{}", source, e.source().begin.line, e.source().begin.column), "", "",
        fmt::format("TOML syntax error: {}", e.description()), "");
  }

  std::map<std::string, OverrideOrigin> override_origin;  // by "section.key"
  apply_overrides(doc, overrides, override_origin);

  std::map<std::string, std::string> where_of;  // "section.key" -> where it was set
  for (const Entry& e : collect_entries(doc, source, override_origin)) {
    read_entry(e, scene);
    where_of[e.section.empty() ? e.name : e.section + "." + e.name] = e.where;
  }

  try {
    make_params(scene.model);
  } catch (const ParamError& pe) {
    const auto it = where_of.find(pe.key());
    const std::string where = it != where_of.end() ? it->second : source + " (default)";
    throw SceneError(where, pe.key(), pe.value(), "out of range", pe.allowed());
  }
  check_consistency(scene, where_of, source);
  scene.where_set = std::move(where_of);
  return scene;
}

Scene load_scene(const std::string& path, const std::vector<std::string>& overrides) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw SceneError(path, "", "", "cannot open the scene file", "");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw SceneError(path, "", "", "cannot read the scene file", "");
  Scene scene = parse_scene(text.str(), path, overrides);
  scene.path = path;
  return scene;
}

double analysis_from_strain(const Scene& scene) {
  return scene.analysis.from_strain.value_or(scene.model.strain * (2.0 / 3.0));
}

namespace {

void append_comment(std::string& out, std::string_view doc) {
  // Wrap at ~96 columns so the --help text stays readable in a terminal.
  std::istringstream words{std::string(doc)};
  std::string word;
  std::size_t column = 0;
  while (words >> word) {
    if (column > 0 && column + 1 + word.size() > 96) {
      out += '\n';
      column = 0;
    }
    if (column == 0) {
      out += '#';
      column = 1;
    }
    out += ' ';
    out += word;
    column += 1 + word.size();
  }
  out += '\n';
}

std::string format_keys(const Scene& scene) {
  std::string out;
  std::string current_section;
  for (const KeyDef& k : schema()) {
    if (k.section != current_section) {
      current_section = k.section;
      out += "\n[" + k.section + "]\n";
    }
    append_comment(out, k.doc);
    // A configuration file fixes N_fib and the box (configuration_file.h): a scene that leaves
    // them to it says so, where a value would contradict the file once it is read.
    if (scene.initial.configuration == InitialKind::file && k.section == "suspension" &&
        (k.name == "fibers" || k.name == "box" || k.name == "concentration") &&
        !scene.where_set.count("suspension." + k.name)) {
      out += "# " + k.name + ": from initial.file\n";
      continue;
    }
    const auto value = k.show(scene);
    out += value ? k.name + " = " + *value + "\n" : "# " + k.name + " = (unset)\n";
  }
  return out;
}

}  // namespace

std::string format_scene(const Scene& scene) {
  std::string out = "# flocsim scene";
  if (!scene.path.empty()) out += " resolved from " + scene.path;
  for (const std::string& o : scene.overrides) out += " --set " + o;
  out += "\n# Units: lengths in fiber radii b, time in 1/gammadot (= strain).\n\n";
  return out + format_keys(scene);
}

std::string default_scene_text() {
  Scene defaults;
  defaults.name = "default";
  std::string out =
      "# flocsim scene: every key with its default value.\n"
      "# Units: lengths in fiber radii b, time in 1/gammadot (= strain), viscosity in eta0.\n"
      "# Unknown keys are errors; --set section.key=value overrides any key.\n\n";
  return out + format_keys(defaults);
}

}  // namespace flocsim
