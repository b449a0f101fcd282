#include "io/sweep_file.h"

#include <fmt/format.h>
#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

namespace flocsim {

namespace {

namespace fs = std::filesystem;

constexpr const char* kSeedKey = "run.seed";

// A key = value of the sweep file, flattened to "section.key".
struct Item {
  std::string key;
  const toml::node* value;
  std::uint32_t line;
};

std::string read_text(const std::string& path, const std::string& what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw SweepError(fmt::format("{}: cannot open the {}", path, what));
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// A scalar node as TOML text (what `--set key=...` takes).
std::string value_text(const toml::node& n) {
  if (const auto* i = n.as_integer()) return fmt::format("{}", i->get());
  if (const auto* f = n.as_floating_point()) return toml_number(f->get(), false);
  if (const auto* b = n.as_boolean()) return b->get() ? "true" : "false";
  std::ostringstream os;
  if (const auto* s = n.as_string()) os << *s;
  else if (const auto* a = n.as_array()) os << *a;
  else if (const auto* t = n.as_table()) os << *t;
  return os.str();
}

bool is_range(const toml::table& t) { return t.contains("from") || t.contains("to"); }

// Entries of a sweep table as "section.key" items in file order. A value that is a table (and,
// where ranges are allowed, not a range) is a scene section: its keys are that section's.
std::vector<Item> flatten(const toml::table& table, bool ranges_allowed) {
  std::vector<Item> items;
  for (const auto& [key, value] : table) {
    const auto* inner = value.as_table();
    if (inner && !(ranges_allowed && is_range(*inner))) {
      for (const auto& [inner_key, inner_value] : *inner)
        items.push_back({std::string(key.str()) + "." + std::string(inner_key.str()), &inner_value,
                         inner_key.source().begin.line});
    } else {
      items.push_back({std::string(key.str()), &value, key.source().begin.line});
    }
  }
  std::stable_sort(items.begin(), items.end(),
                   [](const Item& a, const Item& b) { return a.line < b.line; });
  return items;
}

// One varied key: its values as TOML text, and whether they are integers.
struct Axis {
  std::string key;
  std::vector<std::string> values;
  std::vector<double> numbers;  // for run.seed
  std::uint32_t line = 0;
};

double number_of(const toml::node& n) {
  if (const auto* i = n.as_integer()) return static_cast<double>(i->get());
  return n.as_floating_point()->get();
}

Axis read_axis(const std::string& where, const Item& item) {
  Axis axis{item.key, {}, {}, item.line};
  const std::string at = fmt::format("{}:{}: {}", where, item.line, item.key);
  if (const auto* list = item.value->as_array()) {
    if (list->empty()) throw SweepError(at + " = []: empty list; allowed: a list of one or more values");
    for (const toml::node& v : *list) {
      if (v.is_array() || v.is_table())
        throw SweepError(fmt::format("{} = {}: a list of lists or tables; allowed: a list of values",
                                     at, value_text(*item.value)));
      axis.values.push_back(value_text(v));
      axis.numbers.push_back(v.is_number() ? number_of(v) : NAN);
    }
    return axis;
  }
  const auto* range = item.value->as_table();
  if (!range)
    throw SweepError(fmt::format("{} = {}: not a list or a range; allowed: [a, b, ...] or "
                                 "{{from = a, to = b, count = n}} or {{from, to, step}}",
                                 at, value_text(*item.value)));
  const std::string text = value_text(*item.value);
  for (const auto& [k, v] : *range) {
    const std::string name(k.str());
    if (name != "from" && name != "to" && name != "count" && name != "step" && name != "log")
      throw SweepError(fmt::format("{} = {}: unknown range key {}; allowed: from, to, count, "
                                   "step, log", at, text, name));
    if (name == "log" ? !v.is_boolean() : !v.is_number())
      throw SweepError(fmt::format("{} = {}: range key {} = {} is not a {}", at, text, name,
                                   value_text(v), name == "log" ? "boolean" : "number"));
  }
  if (!range->contains("from") || !range->contains("to"))
    throw SweepError(fmt::format("{} = {}: a range needs both from and to", at, text));
  const double from = number_of(*range->get("from")), to = number_of(*range->get("to"));
  const bool log = range->contains("log") && range->get("log")->as_boolean()->get();
  const toml::node* count_node = range->get("count");
  const toml::node* step_node = range->get("step");
  const bool integer = range->get("from")->is_integer() && range->get("to")->is_integer() &&
                       (!step_node || step_node->is_integer()) && !count_node && !log;
  if (count_node && step_node)
    throw SweepError(fmt::format("{} = {}: give count or step, not both", at, text));
  std::vector<double> values;
  if (count_node) {
    if (!count_node->is_integer())
      throw SweepError(fmt::format("{} = {}: count must be an integer", at, text));
    const std::int64_t count = count_node->as_integer()->get();
    if (count < 1) throw SweepError(fmt::format("{} = {}: empty range (count {}); allowed: count >= 1",
                                                at, text, count));
    if (log && !(from > 0.0 && to > 0.0))
      throw SweepError(fmt::format("{} = {}: a log range needs from > 0 and to > 0", at, text));
    for (std::int64_t i = 0; i < count; ++i) {
      const double t = count == 1 ? 0.0 : static_cast<double>(i) / static_cast<double>(count - 1);
      values.push_back(i == count - 1 ? to
                       : log          ? from * std::pow(to / from, t)
                                      : from + (to - from) * t);
    }
  } else {
    if (log) throw SweepError(fmt::format("{} = {}: a log range needs count", at, text));
    if (!step_node && !integer)
      throw SweepError(fmt::format("{} = {}: give count or step (only an integer range has a "
                                   "default step, 1)", at, text));
    const double step = step_node ? number_of(*step_node) : 1.0;
    if (!(step > 0.0))
      throw SweepError(fmt::format("{} = {}: step must be > 0", at, text));
    // Values from + i step up to `to`, with a margin for the round-off of a decimal step.
    for (std::int64_t i = 0;; ++i) {
      const double v = from + static_cast<double>(i) * step;
      if (v > to + 1e-9 * step) break;
      values.push_back(v);
      if (i > 1000000) throw SweepError(fmt::format("{} = {}: more than a million values", at, text));
    }
    if (values.empty())
      throw SweepError(fmt::format("{} = {}: empty range (from > to); allowed: from <= to", at, text));
  }
  for (double v : values) {
    axis.values.push_back(toml_number(v, integer));
    axis.numbers.push_back(v);
  }
  return axis;
}

// Crossed groups of keys: each row of a group gives one value to every key of the group.
struct Group {
  std::vector<std::string> keys;
  std::vector<std::vector<std::string>> rows;
};

std::string describe(const std::vector<std::pair<std::string, std::string>>& values) {
  std::string s;
  for (const auto& [k, v] : values) s += fmt::format("{}{} = {}", s.empty() ? "" : ", ", k, v);
  return s.empty() ? "the base scene" : s;
}

std::string resolved_text(Scene scene) {
  scene.path.clear();  // where it came from and how is not part of what is run
  scene.overrides.clear();
  return format_scene(scene);
}

}  // namespace

std::string text_hash(const std::string& text) {
  std::uint64_t h = 14695981039346656037ull;  // FNV-1a offset basis
  for (const unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;  // FNV prime
  }
  return fmt::format("{:016x}", h);
}

std::string toml_number(double value, bool integer) {
  if (integer) return fmt::format("{}", std::llround(value));
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  std::string s = fmt::format("{}", value);  // shortest text that reads back exactly
  return s;
}

SweepPoint make_point(const Sweep& sweep, std::vector<std::pair<std::string, std::string>> values) {
  SweepPoint point;
  point.values = std::move(values);
  std::vector<std::string> overrides = sweep.set;
  for (const auto& [k, v] : point.values) overrides.push_back(k + "=" + v);
  const std::vector<std::int64_t> seeds =
      sweep.seeds.empty() ? std::vector<std::int64_t>{-1} : sweep.seeds;  // -1: the scene's own
  for (const std::int64_t seed : seeds) {
    std::vector<std::string> run_overrides = overrides;
    if (seed >= 0) run_overrides.push_back(fmt::format("{}={}", kSeedKey, seed));
    Scene scene;
    try {
      scene = parse_scene(sweep.scene_text, sweep.scene_path, run_overrides);
    } catch (const SceneError& e) {
      const auto it = sweep.key_where.find(e.key());
      const std::string at = it != sweep.key_where.end()
                                 ? fmt::format("{} {}", it->second, e.key())
                                 : fmt::format("{} (base scene {}) {}", sweep.path, e.where(), e.key());
      throw SweepError(fmt::format("{} = {}: {}{} (at the point {}{})", at, e.value(), e.problem(),
                                   e.allowed().empty() ? "" : "; allowed: " + e.allowed(),
                                   describe(point.values),
                                   seed >= 0 ? fmt::format(", run.seed = {}", seed) : ""));
    }
    SweepRun run;
    run.seed = scene.model.seed;
    run.threads = scene.run.threads;
    run.overrides = run_overrides;
    run.scene_text = resolved_text(scene);
    run.id = text_hash(run.scene_text);
    if (point.id.empty()) {
      Scene unseeded = scene;
      unseeded.model.seed = 0;
      point.id = text_hash("point\n" + resolved_text(unseeded));
    }
    point.runs.push_back(std::move(run));
  }
  return point;
}

Sweep load_sweep(const std::string& path) {
  Sweep sweep;
  sweep.path = path;
  sweep.name = fs::path(path).stem().string();
  const std::string text = read_text(path, "sweep file");
  toml::table doc;
  try {
    doc = toml::parse(text, path);
  } catch (const toml::parse_error& e) {
    throw SweepError(fmt::format("{}:{}:{}: TOML syntax error: {}", path, e.source().begin.line,
                                 e.source().begin.column, e.description()));
  }
  const auto at = [&](const toml::node& n) { return fmt::format("{}:{}", path, n.source().begin.line); };
  const std::set<std::string> top_keys{"name", "description", "scene", "set",
                                       "vary", "zip",         "search", "report"};
  for (const auto& [key, value] : doc)
    if (!top_keys.count(std::string(key.str())))
      throw SweepError(fmt::format("{}:{}: {} = {}: unknown key; allowed: name, description, scene, "
                                   "[set], [vary], [[zip]], [search], [report]",
                                   path, key.source().begin.line, key.str(), value_text(value)));
  const auto string_of = [&](const char* key) -> std::optional<std::string> {
    const toml::node* n = doc.get(key);
    if (!n) return std::nullopt;
    if (!n->is_string())
      throw SweepError(fmt::format("{}: {} = {}: not a string", at(*n), key, value_text(*n)));
    return n->as_string()->get();
  };
  if (auto n = string_of("name")) sweep.name = *n;
  if (auto d = string_of("description")) sweep.description = *d;
  const auto scene = string_of("scene");
  if (!scene) throw SweepError(path + ": no scene = \"...\" (the base scene file)");
  sweep.scene_path = (fs::path(path).parent_path() / *scene).lexically_normal().string();
  if (sweep.scene_path.empty()) sweep.scene_path = *scene;
  if (!fs::is_regular_file(sweep.scene_path))
    throw SweepError(fmt::format("{}: scene = \"{}\": no such file ({})", at(*doc.get("scene")),
                                 *scene, sweep.scene_path));
  sweep.scene_text = read_text(sweep.scene_path, "base scene");

  const auto table_of = [&](const char* key) -> const toml::table* {
    const toml::node* n = doc.get(key);
    if (!n) return nullptr;
    if (!n->is_table())
      throw SweepError(fmt::format("{}: {} = {}: not a table; allowed: [{}]", at(*n), key,
                                   value_text(*n), key));
    return n->as_table();
  };
  const auto locate = [&](const std::string& key, std::uint32_t line, const std::string& section) {
    const auto it = sweep.key_where.find(key);
    if (it != sweep.key_where.end())
      throw SweepError(fmt::format("{}:{}: [{}] {}: set twice (also at {})", path, line, section, key,
                                   it->second));
    sweep.key_where[key] = fmt::format("{}:{}: [{}]", path, line, section);
  };

  if (const toml::table* set = table_of("set")) {
    for (const Item& item : flatten(*set, false)) {
      if (item.value->is_array() || item.value->is_table())
        throw SweepError(fmt::format("{}:{}: [set] {} = {}: not a single value (lists go in [vary])",
                                     path, item.line, item.key, value_text(*item.value)));
      locate(item.key, item.line, "set");
      sweep.set.push_back(item.key + "=" + value_text(*item.value));
    }
  }

  std::vector<Group> groups;
  if (const toml::table* vary = table_of("vary")) {
    for (const Item& item : flatten(*vary, true)) {
      const Axis axis = read_axis(path, item);
      locate(item.key, item.line, "vary");
      if (item.key == kSeedKey) {
        for (std::size_t i = 0; i < axis.numbers.size(); ++i) {
          const double s = axis.numbers[i];
          if (!(s >= 0.0 && s == std::floor(s) && s < 9.2e18))
            throw SweepError(fmt::format("{}:{}: [vary] run.seed = {}: not a seed; allowed: "
                                         "integers >= 0", path, item.line, axis.values[i]));
          const auto seed = static_cast<std::int64_t>(s);
          if (std::find(sweep.seeds.begin(), sweep.seeds.end(), seed) != sweep.seeds.end())
            throw SweepError(fmt::format("{}:{}: [vary] run.seed = {}: listed twice (one realisation "
                                         "counted twice)", path, item.line, seed));
          sweep.seeds.push_back(seed);
        }
        continue;
      }
      sweep.varied_keys.push_back(item.key);
      Group g{{item.key}, {}};
      for (const std::string& v : axis.values) g.rows.push_back({v});
      groups.push_back(std::move(g));
    }
  }
  if (const toml::node* zip = doc.get("zip")) {
    const auto* list = zip->as_array();
    if (!list || !list->is_array_of_tables())
      throw SweepError(fmt::format("{}: zip = {}: not a list of tables; allowed: [[zip]] sections",
                                   at(*zip), value_text(*zip)));
    for (const toml::node& table : *list) {
      Group g;
      std::size_t length = 0;
      std::string first;
      for (const Item& item : flatten(*table.as_table(), true)) {
        if (item.key == kSeedKey)
          throw SweepError(fmt::format("{}:{}: [[zip]] run.seed: seeds are realisations of every "
                                       "point; vary them in [vary]", path, item.line));
        const Axis axis = read_axis(path, item);
        locate(item.key, item.line, "zip");
        if (g.keys.empty()) {
          length = axis.values.size();
          first = item.key;
          g.rows.resize(length);
        } else if (axis.values.size() != length) {
          throw SweepError(fmt::format("{}:{}: [[zip]] {} has {} values and {} has {}; zipped keys "
                                       "need as many values each", path, item.line, item.key,
                                       axis.values.size(), first, length));
        }
        g.keys.push_back(item.key);
        sweep.varied_keys.push_back(item.key);
        for (std::size_t i = 0; i < length; ++i) g.rows[i].push_back(axis.values[i]);
      }
      if (!g.keys.empty()) groups.push_back(std::move(g));
    }
  }

  if (const toml::table* search = table_of("search")) {
    SweepSearch s;
    const std::string where_search = at(*doc.get("search"));
    for (const auto& [k, v] : *search) {
      const std::string name(k.str());
      if (name != "key" && name != "low" && name != "high" && name != "width" &&
          name != "flocculated" && name != "verdict" && name != "side" &&
          name != "points_per_round")
        throw SweepError(fmt::format("{}:{}: [search] {} = {}: unknown key; allowed: key, low, high, "
                                     "width, flocculated, verdict, side, points_per_round",
                                     path, k.source().begin.line, name, value_text(v)));
    }
    const auto number = [&](const char* key) {
      const toml::node* n = search->get(key);
      if (!n || !n->is_number())
        throw SweepError(fmt::format("{}: [search] {}{}: a number is needed", where_search, key,
                                     n ? " = " + value_text(*n) : " is missing"));
      return number_of(*n);
    };
    const toml::node* key = search->get("key");
    if (!key || !key->is_string())
      throw SweepError(fmt::format("{}: [search] key{}: the scene key to search, as a string, "
                                   "e.g. key = \"contact.mu_stat\"", where_search,
                                   key ? " = " + value_text(*key) : " is missing"));
    s.key = key->as_string()->get();
    if (s.key == kSeedKey)
      throw SweepError(fmt::format("{}: [search] key = \"run.seed\": a seed has no threshold",
                                   where_search));
    locate(s.key, key->source().begin.line, "search");
    s.low = number("low");
    s.high = number("high");
    s.width = number("width");
    s.integer = search->get("low")->is_integer() && search->get("high")->is_integer();
    if (!(s.low < s.high))
      throw SweepError(fmt::format("{}: [search] low = {}, high = {}: empty bracket; allowed: low < "
                                   "high", where_search, toml_number(s.low, s.integer),
                                   toml_number(s.high, s.integer)));
    if (!(s.width > 0.0))
      throw SweepError(fmt::format("{}: [search] width = {}: allowed: width > 0", where_search,
                                   toml_number(s.width, false)));
    if (const toml::node* v = search->get("verdict")) {
      const auto* name = v->as_string();
      if (!name || name->get().empty())
        throw SweepError(fmt::format("{}: [search] verdict = {}: allowed: the name of a boolean of "
                                     "the point's analysis, e.g. \"flocculated\" or \"intact\"",
                                     at(*v), value_text(*v)));
      s.verdict = name->get();
    }
    // flocculated = ... for the default verdict; side = ... for any verdict.
    for (const char* side_key : {"flocculated", "side"}) {
      const toml::node* f = search->get(side_key);
      if (!f) continue;
      if (std::string(side_key) == "flocculated" && s.verdict != "flocculated")
        throw SweepError(fmt::format("{}: [search] flocculated = {} with verdict = \"{}\": give the "
                                     "side of that verdict as side = \"above\" or \"below\"",
                                     at(*f), value_text(*f), s.verdict));
      const auto* side = f->as_string();
      if (!side || (side->get() != "above" && side->get() != "below"))
        throw SweepError(fmt::format("{}: [search] {} = {}: allowed: \"above\" (the threshold is "
                                     "the lowest value where {} holds) or \"below\"",
                                     at(*f), side_key, value_text(*f), s.verdict));
      s.true_above = side->get() == "above";
    }
    if (const toml::node* p = search->get("points_per_round")) {
      if (!p->is_integer() || p->as_integer()->get() < 1 || p->as_integer()->get() > 64)
        throw SweepError(fmt::format("{}: [search] points_per_round = {}: allowed: an integer in "
                                     "[1, 64]", at(*p), value_text(*p)));
      s.points_per_round = static_cast<int>(p->as_integer()->get());
    }
    sweep.varied_keys.push_back(s.key);
    sweep.search = s;
  }

  if (const toml::table* report = table_of("report")) {
    for (const auto& [k, v] : *report) {
      const std::string name(k.str());
      const std::string line = fmt::format("{}:{}", path, k.source().begin.line);
      if (name != "map" && name != "curve")
        throw SweepError(fmt::format("{}: [report] {} = {}: unknown key; allowed: map, curve", line,
                                     name, value_text(v)));
      const auto* list = v.as_array();
      if (!list || list->size() != 2 || !(*list)[0].is_string() || !(*list)[1].is_string())
        throw SweepError(fmt::format("{}: [report] {} = {}: allowed: two strings, [x, y]", line, name,
                                     value_text(v)));
      const std::string x = (*list)[0].as_string()->get(), y = (*list)[1].as_string()->get();
      const auto varied = [&](const std::string& key) {
        return std::find(sweep.varied_keys.begin(), sweep.varied_keys.end(), key) !=
               sweep.varied_keys.end();
      };
      const auto metric = [](const std::string& m) {
        return std::find(std::begin(kSweepMetrics), std::end(kSweepMetrics), m) != std::end(kSweepMetrics);
      };
      const std::string keys = fmt::format("{}", fmt::join(sweep.varied_keys, ", "));
      if (!varied(x))
        throw SweepError(fmt::format("{}: [report] {} x = \"{}\": not a varied key; allowed: {}", line,
                                     name, x, keys.empty() ? "(none varied)" : keys));
      if (name == "map" && !varied(y))
        throw SweepError(fmt::format("{}: [report] map y = \"{}\": not a varied key; allowed: {}", line,
                                     y, keys));
      if (name == "curve" && !metric(y))
        throw SweepError(fmt::format("{}: [report] curve y = \"{}\": not a metric; allowed: {}", line,
                                     y, fmt::join(kSweepMetrics, ", ")));
      (name == "map" ? sweep.report_map : sweep.report_curve) = {x, y};
    }
  }

  // Crossed expansion, the first group slowest; every point resolved before anything runs.
  std::vector<std::vector<std::pair<std::string, std::string>>> combinations;
  std::vector<std::size_t> index(groups.size(), 0);
  while (true) {
    std::vector<std::pair<std::string, std::string>> values;
    for (std::size_t g = 0; g < groups.size(); ++g)
      for (std::size_t k = 0; k < groups[g].keys.size(); ++k)
        values.emplace_back(groups[g].keys[k], groups[g].rows[index[g]][k]);
    combinations.push_back(std::move(values));
    std::size_t g = groups.size();
    while (g > 0 && ++index[g - 1] == groups[g - 1].rows.size()) index[--g] = 0;
    if (g == 0) break;
  }
  if (sweep.search) {
    // One search per combination of the other keys; round 0 is the two ends of each bracket.
    const SweepSearch& s = *sweep.search;
    for (const auto& values : combinations) {
      for (const double end : {s.low, s.high}) {
        auto point_values = values;
        point_values.emplace_back(s.key, toml_number(end, s.integer));
        sweep.points.push_back(make_point(sweep, std::move(point_values)));
      }
    }
    sweep.search_combinations = std::move(combinations);
  } else {
    for (auto& values : combinations) sweep.points.push_back(make_point(sweep, std::move(values)));
  }
  std::set<std::string> ids;
  for (const SweepPoint& p : sweep.points)
    if (!ids.insert(p.id).second)
      throw SweepError(fmt::format("{}: the point {} is listed twice (the same resolved scene)", path,
                                   describe(p.values)));
  return sweep;
}

}  // namespace flocsim
