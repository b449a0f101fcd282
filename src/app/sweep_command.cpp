// `flocsim sweep`: parameter sweeps run by Snakemake (workflow/Snakefile), on local cores or
// through Slurm.
//
//   expand  SWEEP            the runs of a sweep file, each with its id (io/sweep_file.h)
//   run     SWEEP -o DIR     resolve every run, write DIR/plan.json and DIR/runs/<id>/scene.toml,
//                            call snakemake; a [search] runs round after round of bisection
//   collect DIR              the table DIR/sweep.csv and DIR/sweep.json from the analyses
//                            (the workflow's last rule)
//   report  DIR              plots from the table alone (workflow/scripts/sweep_report.py)
//   status  DIR              where each run stands: done, failed, half-way (with its strain,
//                            speed and ETA), or waiting; whether a `sweep run` holds DIR;
//                            --interim: the half-way runs' g(0.01L), <n_c>, flocs so far
//
// Layout of DIR: runs/<run id>/{scene.toml, run.h5, run.json (its own `flocsim analyze --json`),
// run.log, benchmark.tsv}, points/<point id>.json (`flocsim analyze` of the point's runs, pooled
// over their seeds), plan.json, sweep.csv, sweep.json, search.json (a search's rounds).
#include <fcntl.h>
#include <hdf5.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <regex>
#include <set>
#include <sstream>

#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "app/commands.h"
#include "flocsim_version.h"
#include "analysis/trajectory_analysis.h"
#include "io/h5md.h"
#include "io/journaled_file.h"
#include "io/scene.h"
#include "io/sweep_file.h"

#ifndef FLOCSIM_SOURCE_DIR
#define FLOCSIM_SOURCE_DIR "."
#endif

namespace flocsim::app {

namespace {

namespace fs = std::filesystem;
using json = nlohmann::ordered_json;

constexpr const char* kPlanFile = "plan.json";

// g(r) over this range of r/L is reported beside g(0.01 L) (DESIGN §5).
constexpr double kGrFrom = 0.02, kGrTo = 0.2;

class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

std::string read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + path.string());
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Writes through a temporary file and a rename, so a reader (or a killed writer) never leaves
// half a file.
void write_file(const fs::path& path, const std::string& text) {
  const fs::path part = path.string() + ".part";
  {
    std::ofstream out(part, std::ios::binary);
    out << text;
    if (!out) throw std::runtime_error("cannot write " + part.string());
  }
  fs::rename(part, path);
}

json read_json(const fs::path& path) {
  try {
    return json::parse(read_file(path));
  } catch (const json::exception& e) {
    throw std::runtime_error(fmt::format("{}: not valid JSON: {}", path.string(), e.what()));
  }
}

std::string self_executable() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string("flocsim") : p.string();
}

// `read(file id)` of a trajectory opened read-only, HDF5's error printing off (a missing group
// or attribute is an answer here, not an error); nullopt if the file cannot be opened.
template <class Read>
auto read_trajectory_quietly(const fs::path& file, Read read) -> decltype(read(hid_t{})) {
  H5E_auto2_t handler;
  void* data;
  H5Eget_auto2(H5E_DEFAULT, &handler, &data);
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  decltype(read(hid_t{})) value;
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (f >= 0) {
    value = read(f);
    H5Fclose(f);
  }
  H5Eset_auto2(H5E_DEFAULT, handler, data);
  return value;
}

// /h5md/creator@version of a trajectory: the engine that made it; nullopt if it cannot be read.
std::optional<std::string> creator_version(const fs::path& file) {
  return read_trajectory_quietly(file, [](hid_t f) {
    std::optional<std::string> version;
    if (H5Aexists_by_name(f, "/h5md/creator", "version", H5P_DEFAULT) <= 0) return version;
    const hid_t a = H5Aopen_by_name(f, "/h5md/creator", "version", H5P_DEFAULT, H5P_DEFAULT);
    const hid_t t = H5Tcopy(H5T_C_S1);
    H5Tset_size(t, H5T_VARIABLE);
    H5Tset_cset(t, H5T_CSET_UTF8);  // as written (io/h5md.cpp): no conversion between sets
    char* text = nullptr;
    if (a >= 0 && H5Aread(a, t, &text) >= 0 && text) {
      version = text;
      H5free_memory(text);
    }
    H5Tclose(t);
    if (a >= 0) H5Aclose(a);
    return version;
  });
}

// /analysis@run_wall_seconds_total: the wall time of a finished run's steps over all the
// processes that took them (`flocsim run`, a resumed run included); nullopt where the run was
// made by an engine that did not record it.
std::optional<double> recorded_wall_seconds(const fs::path& file) {
  return read_trajectory_quietly(file, [](hid_t f) {
    std::optional<double> seconds;
    if (H5Aexists_by_name(f, "/analysis", kRunWallSecondsTotal, H5P_DEFAULT) <= 0) return seconds;
    const hid_t a = H5Aopen_by_name(f, "/analysis", kRunWallSecondsTotal, H5P_DEFAULT, H5P_DEFAULT);
    double value = 0.0;
    if (a >= 0 && H5Aread(a, H5T_NATIVE_DOUBLE, &value) >= 0) seconds = value;
    if (a >= 0) H5Aclose(a);
    return seconds;
  });
}

// Holds an exclusive flock on DIR/.sweep.lock for the life of the process: one `sweep run` per
// directory at a time. The kernel drops it when the process dies, however it dies.
class DirectoryLock {
 public:
  explicit DirectoryLock(const fs::path& dir) {
    const fs::path path = dir / ".sweep.lock";
    fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) throw UsageError(fmt::format("cannot open {}: {}", path.string(), std::strerror(errno)));
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0)
      throw UsageError(fmt::format("{} is in use by another `flocsim sweep run`", dir.string()));
  }
  ~DirectoryLock() { ::close(fd_); }
  DirectoryLock(const DirectoryLock&) = delete;
  DirectoryLock& operator=(const DirectoryLock&) = delete;

 private:
  int fd_ = -1;
};

pid_t g_child = 0;           // the child's process group (its pid)
volatile sig_atomic_t g_forwarded = 0;  // a signal was forwarded to it
extern "C" void forward_signal(int sig) {
  // A hangup (the terminal closed) stops the runs as SIGTERM does: they checkpoint.
  if (g_child > 0) ::kill(-g_child, sig == SIGHUP ? SIGTERM : sig);
  g_forwarded = 1;
}

// Runs argv in a process group of its own and forwards SIGINT/SIGTERM/SIGHUP to the whole group: to
// snakemake, which on a signal only waits for its jobs, and to the runs themselves, which
// checkpoint and stop (`flocsim run`, README.md). After a forwarded signal it returns only once
// every process of the group has ended (at most kDrainSeconds), so that a run still writing its
// checkpoint is not left behind by a sweep that a user restarts at once.
int spawn(const std::vector<std::string>& argv) {
  constexpr double kDrainSeconds = 60.0;  // longer than a run's 20 s wait for a step to end
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error(fmt::format("fork: {}", std::strerror(errno)));
  if (pid == 0) {
    ::setpgid(0, 0);
    ::execvp(args[0], args.data());
    fmt::print(stderr, "flocsim sweep: cannot run {}: {}\n", argv[0], std::strerror(errno));
    ::_exit(127);
  }
  ::setpgid(pid, pid);  // also here: a signal may come before the child has run
  g_forwarded = 0;
  g_child = pid;
  struct sigaction forward {}, old_int {}, old_term {}, old_hup {};
  forward.sa_handler = forward_signal;
  sigemptyset(&forward.sa_mask);
  sigaction(SIGINT, &forward, &old_int);
  sigaction(SIGTERM, &forward, &old_term);
  sigaction(SIGHUP, &forward, &old_hup);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (g_forwarded) {
    const auto start = std::chrono::steady_clock::now();
    bool announced = false;
    while (::kill(-pid, 0) == 0 &&
           std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() <
               kDrainSeconds) {
      if (!announced)
        fmt::print(stderr, "flocsim sweep: waiting for the runs to write their checkpoints\n");
      announced = true;
      ::usleep(100000);
    }
  }
  sigaction(SIGINT, &old_int, nullptr);
  sigaction(SIGTERM, &old_term, nullptr);
  sigaction(SIGHUP, &old_hup, nullptr);
  g_child = 0;
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  return 128 + WTERMSIG(status);
}

bool on_path(const std::string& program) {
  const char* path = std::getenv("PATH");
  std::istringstream dirs(path ? path : "");
  std::string dir;
  while (std::getline(dirs, dir, ':'))
    if (!dir.empty() && ::access((fs::path(dir) / program).c_str(), X_OK) == 0) return true;
  return false;
}

// ---- the plan: what the workflow runs --------------------------------------------------------

json point_json(const SweepPoint& p) {
  json values = json::object();
  for (const auto& [k, v] : p.values) values[k] = v;
  json runs = json::array();
  for (const SweepRun& r : p.runs)
    runs.push_back({{"id", r.id}, {"seed", r.seed}, {"threads", r.threads}, {"overrides", r.overrides}});
  return {{"id", p.id}, {"values", values}, {"runs", runs}};
}

json plan_json(const Sweep& sweep, const std::vector<SweepPoint>& points, bool allow_mixed) {
  json pts = json::array();
  for (const SweepPoint& p : points) pts.push_back(point_json(p));
  json report = json::object();
  if (!sweep.report_map.empty()) report["map"] = sweep.report_map;
  if (!sweep.report_curve.empty()) report["curve"] = sweep.report_curve;
  return {{"sweep", sweep.name},
          {"description", sweep.description},
          {"sweep_file", fs::absolute(sweep.path).lexically_normal().string()},
          {"base_scene", fs::absolute(sweep.scene_path).lexically_normal().string()},
          {"flocsim", self_executable()},
          {"flocsim_version", FLOCSIM_VERSION},
          {"allow_mixed_versions", allow_mixed},
          {"varied", sweep.varied_keys},
          {"report", report},
          {"points", pts}};
}

// Writes each run's scene (only when missing: Snakemake reruns a job whose input is newer than
// its output) and checks that no finished or half-way run was made by another engine version.
void prepare_runs(const fs::path& dir, const std::vector<SweepPoint>& points, bool allow_mixed) {
  std::vector<std::string> foreign;
  for (const SweepPoint& p : points)
    for (const SweepRun& r : p.runs) {
      const fs::path run_dir = dir / "runs" / r.id;
      fs::create_directories(run_dir);
      const fs::path scene = run_dir / "scene.toml";
      if (!fs::exists(scene) || read_file(scene) != r.scene_text) write_file(scene, r.scene_text);
      if (!fs::exists(run_dir / "run.h5")) continue;
      const auto version = creator_version(run_dir / "run.h5");
      if (version && *version != FLOCSIM_VERSION)
        foreign.push_back(fmt::format("{} (flocsim {})", (run_dir / "run.h5").string(), *version));
    }
  if (!foreign.empty() && !allow_mixed)
    throw UsageError(fmt::format(
        "{} run{} in {} {} made by another engine version than this flocsim ({}): {}{}. A sweep does "
        "not mix results of different engine versions: use a new -o DIR, or pass "
        "--allow-mixed-versions to keep them (the table records each row's version)",
        foreign.size(), foreign.size() > 1 ? "s" : "", dir.string(), foreign.size() > 1 ? "were" : "was",
        FLOCSIM_VERSION, foreign.front(), foreign.size() > 1 ? fmt::format(" and {} more", foreign.size() - 1) : ""));
}

struct RunSettings {
  fs::path dir;
  std::string workflow;
  bool slurm = false;
  std::string profile;
  int cores = 1;
  std::optional<int> jobs;
  bool allow_mixed = false;
  std::vector<std::string> snakemake_args;
};

int call_snakemake(const RunSettings& s) {
  if (!on_path("snakemake"))
    throw UsageError("snakemake is not on PATH; install Debian's snakemake (scripts/install-deps.sh)");
  std::vector<std::string> argv{"snakemake",   "--snakefile",     s.workflow,
                                "--directory", s.dir.string(),    "--config",
                                fmt::format("plan={}", kPlanFile),
                                // A rerun is decided by missing outputs and file times only, not
                                // by a changed workflow text or parameters.
                                "--rerun-triggers", "mtime", "--rerun-incomplete",
                                // DIR is held by this process's flock (DirectoryLock): a lock
                                // left by a killed snakemake must not block the resume.
                                "--nolock", "--quiet", "rules"};
  if (s.slurm) {
    argv.insert(argv.end(), {"--profile", s.profile, "--local-cores", "1"});
    if (s.jobs) argv.insert(argv.end(), {"--jobs", std::to_string(*s.jobs)});
  } else {
    argv.insert(argv.end(), {"--cores", std::to_string(s.cores)});
  }
  argv.insert(argv.end(), s.snakemake_args.begin(), s.snakemake_args.end());
  std::string line;
  for (const std::string& a : argv) line += (line.empty() ? "" : " ") + a;
  fmt::print(stderr, "flocsim sweep: {}\n", line);
  return spawn(argv);
}

// The boolean `verdict` of a point's analysis (`flocsim analyze --json` of its runs).
bool point_verdict(const fs::path& dir, const SweepPoint& p, const std::string& verdict) {
  const fs::path file = dir / "points" / (p.id + ".json");
  const json a = read_json(file);
  if (a.value("failed", false)) {
    const json& first = a.at("runs_failed").at(0);
    throw UsageError(fmt::format("{}: the engine stopped every run of this point (run {}: {}), so the "
                                 "bisection has no verdict there; see the runs' run.log",
                                 file.string(), first.value("run", "?"), first.value("reason", "?")));
  }
  if (!a.contains(verdict) || !a.at(verdict).is_boolean())
    throw UsageError(fmt::format("{}: the point's analysis has no boolean \"{}\" ([search] verdict); "
                                 "its booleans: {}", file.string(), verdict, [&] {
                                   std::vector<std::string> names;
                                   for (const auto& [k, v] : a.items())
                                     if (v.is_boolean()) names.push_back(k);
                                   return fmt::format("{}", fmt::join(names, ", "));
                                 }()));
  return a.at(verdict).get<bool>();
}

// ---- the table ---------------------------------------------------------------------------------

double wall_seconds(const fs::path& benchmark) {
  // Snakemake's benchmark file: a header line, then "s\th:m:s\t..." of the job's last execution.
  std::istringstream lines(read_file(benchmark));
  std::string header, values;
  std::getline(lines, header);
  std::getline(lines, values);
  return std::stod(values.substr(0, values.find('\t')));
}

std::string csv_field(const std::string& text) {
  if (text.find_first_of(",\"\n\r") == std::string::npos) return text;
  std::string out = "\"";
  for (char c : text) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

std::string csv_value(const json& v) {
  if (v.is_null()) return "";
  if (v.is_string()) return csv_field(v.get<std::string>());
  if (v.is_boolean()) return v.get<bool>() ? "1" : "0";
  if (v.is_number_integer()) return fmt::format("{}", v.get<std::int64_t>());
  if (v.is_number()) return fmt::format("{}", v.get<double>());  // shortest exact text
  return csv_field(v.dump());
}

// A varied value (TOML text) as a JSON value: a number if it is one.
json typed_value(const std::string& toml_text) {
  try {
    const json v = json::parse(toml_text);
    if (v.is_number() || v.is_boolean() || v.is_string()) return v;
  } catch (const json::exception&) {
  }
  return toml_text;
}

// `partial`: the points whose analysis is not written yet (runs unfinished) are left out and
// listed in sweep.json as "missing_points", so that a long sweep has an interim table.
int collect(const fs::path& dir, bool partial = false) {
  const json plan = read_json(dir / kPlanFile);
  const bool allow_mixed = plan.value("allow_mixed_versions", false);
  json rows = json::array();
  json missing = json::array();
  std::set<std::string> versions;
  for (const json& point : plan.at("points")) {
    const std::string id = point.at("id");
    const fs::path analysis = dir / "points" / (id + ".json");
    if (!fs::exists(analysis)) {
      if (!partial)
        throw SweepError(fmt::format(
            "point {} has no analysis yet ({} is missing: its runs have not finished); finish "
            "the sweep with `flocsim sweep run`, or take an interim table with `flocsim sweep "
            "collect --partial`",
            id, analysis.string()));
      missing.push_back(id);
      continue;
    }
    const json a = read_json(analysis);
    json row;
    row["point"] = id;
    for (const auto& [k, v] : point.at("values").items()) row[k] = typed_value(v.get<std::string>());
    // Runs the engine stopped (scripts/run_point.sh) are left out of the point's analysis.
    row["failed_runs"] = a.contains("runs_failed") ? a.at("runs_failed").size() : 0;
    if (a.value("failed", false)) {  // every run of the point stopped: no statistics
      for (const char* metric : kSweepMetrics) row[metric] = nullptr;
      row["seeds"] = 0;
    }
    std::vector<std::string> run_versions, seeds, run_ids;
    double wall = 0.0;
    for (const json& r : point.at("runs")) {
      const fs::path run_dir = dir / "runs" / r.at("id").get<std::string>();
      // A run resumed by a later job: Snakemake's benchmark holds that job's time only.
      const auto recorded = recorded_wall_seconds(run_dir / "run.h5");
      wall += recorded ? *recorded : wall_seconds(run_dir / "benchmark.tsv");
      const std::string v = creator_version(run_dir / "run.h5").value_or("unknown");
      if (std::find(run_versions.begin(), run_versions.end(), v) == run_versions.end())
        run_versions.push_back(v);
      versions.insert(v);
      seeds.push_back(fmt::format("{}", r.at("seed").get<std::int64_t>()));
      run_ids.push_back(r.at("id"));
    }
    row["wall_s"] = std::round(wall * 1e4) / 1e4;  // benchmark.tsv has 0.1 ms resolution
    std::string version_text;
    for (const std::string& v : run_versions) version_text += (version_text.empty() ? "" : " ") + v;
    row["flocsim_version"] = version_text;
    std::string seed_text, id_text;
    for (const std::string& s : seeds) seed_text += (seed_text.empty() ? "" : " ") + s;
    for (const std::string& s : run_ids) id_text += (id_text.empty() ? "" : " ") + s;
    row["seed_values"] = seed_text;
    row["runs"] = id_text;
    row["scene"] = read_file(dir / "runs" / run_ids.front() / "scene.toml");
    if (a.value("failed", false)) {
      row["g_r"] = json::array();
      rows.push_back(std::move(row));
      continue;
    }
    // One run: `analyze` prints that run's object; several: the pooled one with "runs".
    const json runs = a.contains("runs") ? a.at("runs") : json::array({a});
    row["g_001L"] = a.at("g_001L");
    row["g_001L_error"] = a.contains("g_001L_error") ? a.at("g_001L_error") : json(nullptr);
    row["flocculated"] = a.at("flocculated");
    row["n_c"] = a.at("n_c");
    row["eta_sp"] = a.at("eta_sp");
    // <pp>_xz and the floc count are the means of the runs' (analyze pools only g(r)).
    double pp_xz = 0.0, flocs = 0.0;
    for (const json& r : runs) {
      pp_xz += r.at("pp").at(0).at(2).get<double>();
      flocs += static_cast<double>(r.at("flocs").size());
    }
    const auto n = static_cast<double>(runs.size());
    row["pp_xz"] = pp_xz / n;
    row["flocs"] = flocs / n;
    row["seeds"] = runs.size();  // the runs pooled: those the engine did not stop
    // g(r) over 0.02-0.2 L: the pooled bins inside that range, and their mean weighted by the
    // ideal-gas count of each bin (shell volume), i.e. all their pairs over all their ideal pairs.
    json g_r = json::array();
    double weighted = 0.0, volume = 0.0;
    const json& bins = a.at("g_r");
    const double width = bins.size() >= 2 ? bins[1][0].get<double>() - bins[0][0].get<double>() : 0.0;
    for (const json& b : bins) {
      const double r = b[0].get<double>(), lo = r - width / 2, hi = r + width / 2;
      if (lo < kGrFrom - 1e-9 || hi > kGrTo + 1e-9 || b[1].is_null()) continue;
      g_r.push_back(b);
      const double shell = hi * hi * hi - lo * lo * lo;
      weighted += b[1].get<double>() * shell;
      volume += shell;
    }
    row["g_002_02L"] = volume > 0 ? json(weighted / volume) : json(nullptr);
    // Its error, <n_c> counted as distinct other fibers and S at the box's lowest wave numbers
    // (the mean of its three modes), as `analyze` gives them: for several seeds from the spread
    // between the runs, for one from batch means over the window.
    const auto field = [&](const char* key, const char* part) {
      return a.contains(key) && a.at(key).contains(part) ? a.at(key).at(part) : json(nullptr);
    };
    row["g_002_02L_error"] = field("g_band", "error");
    row["n_c_fiber_pairs"] = field("n_c_fibers", "mean");
    json S = nullptr;
    if (a.contains("structure_factor")) {
      double sum = 0.0;
      bool defined = true;
      for (const json& mode : a.at("structure_factor")) {
        defined = defined && mode.at("S").is_number();
        if (defined) sum += mode.at("S").get<double>();
      }
      if (defined && !a.at("structure_factor").empty())
        S = sum / static_cast<double>(a.at("structure_factor").size());
    }
    row["S_k_min"] = S;
    row["g_r"] = g_r;
    rows.push_back(std::move(row));
  }
  if (versions.size() > 1 && !allow_mixed) {
    fmt::print(stderr, "flocsim sweep collect: {} holds runs of {} engine versions ({}); a table "
               "does not mix them unless the sweep was run with --allow-mixed-versions\n",
               dir.string(), versions.size(), fmt::join(versions, ", "));
    return kExitBadInput;
  }

  std::vector<std::string> columns{"point"};
  for (const json& k : plan.at("varied")) columns.push_back(k);
  columns.insert(columns.end(), std::begin(kSweepMetrics), std::end(kSweepMetrics));
  columns.insert(columns.end(), {"failed_runs", "seed_values", "flocsim_version", "runs", "scene"});
  std::string csv;
  for (std::size_t c = 0; c < columns.size(); ++c) csv += (c ? "," : "") + csv_field(columns[c]);
  csv += "\n";
  for (const json& row : rows) {
    for (std::size_t c = 0; c < columns.size(); ++c)
      csv += (c ? "," : "") + (row.contains(columns[c]) ? csv_value(row.at(columns[c])) : "");
    csv += "\n";
  }
  write_file(dir / "sweep.csv", csv);
  json table{{"sweep", plan.at("sweep")},
             {"description", plan.at("description")},
             {"sweep_file", plan.at("sweep_file")},
             {"base_scene", plan.at("base_scene")},
             {"flocsim_version", plan.at("flocsim_version")},
             {"varied", plan.at("varied")},
             {"columns", columns},
             {"g_r_range", {kGrFrom, kGrTo}},
             {"report", plan.at("report")},
             {"rows", rows}};
  if (partial) table["missing_points"] = missing;
  write_file(dir / "sweep.json", table.dump(1) + "\n");
  fmt::print("flocsim sweep collect: {} points -> {}, {}\n", rows.size(),
             (dir / "sweep.csv").string(), (dir / "sweep.json").string());
  if (!missing.empty())
    fmt::print("flocsim sweep collect: --partial: {} of {} points not analysed yet, left out "
               "(sweep.json \"missing_points\")\n",
               missing.size(), plan.at("points").size());
  return kExitOk;
}

// ---- the subcommands ---------------------------------------------------------------------------

int expand(const SweepOptions& o) {
  const Sweep sweep = load_sweep(o.sweep);
  std::size_t runs = 0;
  for (const SweepPoint& p : sweep.points) runs += p.runs.size();
  if (o.json) {
    fmt::print("{}\n", plan_json(sweep, sweep.points, false).dump(1));
    return kExitOk;
  }
  fmt::print("sweep {}: {} point{}, {} run{} (base scene {}){}\n", sweep.name, sweep.points.size(),
             sweep.points.size() == 1 ? "" : "s", runs, runs == 1 ? "" : "s", sweep.scene_path,
             sweep.search ? fmt::format("; a search on {}: its first round, the bracket ends",
                                        sweep.search->key)
                          : "");
  fmt::print("{:<16}  {:<16}  {:>6}  {}\n", "point", "run", "seed", "values");
  for (const SweepPoint& p : sweep.points)
    for (const SweepRun& r : p.runs) {
      std::string values;
      for (const auto& [k, v] : p.values) values += fmt::format("{}{}={}", values.empty() ? "" : " ", k, v);
      fmt::print("{:<16}  {:<16}  {:>6}  {}\n", p.id, r.id, r.seed, values);
    }
  return kExitOk;
}

struct Bracket {
  double low, high;
};

// One bisection of a [search]: the values of the other varied keys it runs at, its verdicts so
// far (searched value -> verdict), its rounds and its bracket.
struct Bisection {
  std::vector<std::pair<std::string, std::string>> fixed;
  std::map<double, bool> verdicts;
  json rounds = json::array();
  Bracket bracket{0.0, 0.0};
  bool done = false;
  json result;
};

std::string describe_values(const std::vector<std::pair<std::string, std::string>>& values) {
  std::string text;
  for (const auto& [k, v] : values) text += fmt::format("{}{} = {}", text.empty() ? "" : ", ", k, v);
  return text;
}

// Runs a [search]: one bisection per combination of the other varied keys, all advanced together
// (one Snakemake call per round, so the runs of different bisections share the cores). Round 0
// is the bracket ends, then points_per_round points spread inside each bracket per round, until
// high - low < width. Assumes one change of verdict along the key.
int search(const Sweep& sweep, const RunSettings& s) {
  const SweepSearch& q = *sweep.search;
  std::vector<SweepPoint> points = sweep.points;  // every point so far, so the table holds all
  std::vector<Bisection> bisections;
  for (const auto& fixed : sweep.search_combinations) {
    Bisection b;
    b.fixed = fixed;
    b.bracket = {q.low, q.high};
    bisections.push_back(std::move(b));
  }
  const auto side = [&](bool holds) { return holds == q.true_above; };
  const auto word = [&](bool holds) { return holds ? q.verdict : "not " + q.verdict; };
  const auto where = [&](const Bisection& b) {
    return b.fixed.empty() ? std::string() : fmt::format(" at {}", describe_values(b.fixed));
  };
  const auto finish = [&](Bisection& b) {
    b.done = true;
    const Bracket& r = b.bracket;
    fmt::print("flocsim sweep: {}{}: the verdict changes between {} = {:.6g} ({}) and {:.6g} ({}); "
               "width {:.3g} (asked < {:.3g}) after {} rounds, {} points\n",
               q.verdict, where(b), q.key, r.low, word(b.verdicts.at(r.low)), r.high,
               word(b.verdicts.at(r.high)), r.high - r.low, q.width, b.rounds.size(),
               b.verdicts.size());
    b.result = {{"key", q.key},     {"found", true},    {"low", r.low},
                {"high", r.high},   {"width", q.width}, {"verdict", q.verdict},
                {"side", q.true_above ? "above" : "below"}, {"rounds", b.rounds}};
    if (q.verdict == "flocculated") b.result["flocculated"] = q.true_above ? "above" : "below";
  };
  // search.json after every round: a finished bisection's result, an open one's bracket so far.
  const auto state_of = [&](const Bisection& b) {
    if (b.done) return b.result;
    return json{{"key", q.key},        {"done", false}, {"low", b.bracket.low},
                {"high", b.bracket.high}, {"verdict", q.verdict}, {"rounds", b.rounds}};
  };
  const auto write_result = [&] {
    json out;
    if (bisections.size() == 1 && bisections.front().fixed.empty()) {
      out = state_of(bisections.front());
    } else {
      json list = json::array();
      for (const Bisection& b : bisections) {
        json values = json::object();
        for (const auto& [k, v] : b.fixed) values[k] = typed_value(v);
        json entry{{"values", values}};
        const json state = state_of(b);
        for (const auto& [k, v] : state.items()) entry[k] = v;
        list.push_back(entry);
      }
      out = {{"key", q.key}, {"verdict", q.verdict}, {"side", q.true_above ? "above" : "below"},
             {"searches", list}};
    }
    write_file(s.dir / "search.json", out.dump(1) + "\n");
  };

  for (int round = 0;; ++round) {
    // This round's values of every open bisection, and their points.
    std::vector<std::vector<std::pair<double, std::string>>> asked(bisections.size());
    for (std::size_t k = 0; k < bisections.size(); ++k) {
      Bisection& b = bisections[k];
      if (b.done) continue;
      if (round == 0) {
        asked[k] = {{q.low, points[2 * k].id}, {q.high, points[2 * k + 1].id}};
        continue;
      }
      for (int j = 1; j <= q.points_per_round; ++j) {
        double v = b.bracket.low + (b.bracket.high - b.bracket.low) * j / (q.points_per_round + 1);
        if (q.integer) v = std::round(v);
        const bool fresh = std::none_of(asked[k].begin(), asked[k].end(),
                                        [&](const auto& a) { return a.first == v; });
        if (v > b.bracket.low && v < b.bracket.high && !b.verdicts.count(v) && fresh) {
          auto values = b.fixed;
          values.emplace_back(q.key, toml_number(v, q.integer));
          points.push_back(make_point(sweep, std::move(values)));
          asked[k].emplace_back(v, points.back().id);
        }
      }
      if (asked[k].empty()) finish(b);  // integers: no value left inside the bracket
    }
    if (std::all_of(asked.begin(), asked.end(), [](const auto& a) { return a.empty(); })) break;
    prepare_runs(s.dir, points, s.allow_mixed);
    write_file(s.dir / kPlanFile, plan_json(sweep, points, s.allow_mixed).dump(1) + "\n");
    for (std::size_t k = 0; k < bisections.size(); ++k) {
      if (asked[k].empty()) continue;
      std::vector<double> values;
      for (const auto& a : asked[k]) values.push_back(a.first);
      fmt::print(stderr, "flocsim sweep: search round {}{}: {} = {}\n", round, where(bisections[k]),
                 q.key, fmt::join(values, ", "));
    }
    if (const int status = call_snakemake(s); status != 0) return status;
    // Snakemake may stop short of the round's analyses where --snakemake-arg gave it targets
    // (one run first) or --dry-run: the round is judged on the next call.
    int missing = 0;
    for (const auto& a : asked)
      for (const auto& [v, id] : a) missing += !fs::exists(s.dir / "points" / (id + ".json"));
    if (missing > 0) {
      fmt::print(stderr, "flocsim sweep: search round {}: {} of its points not analysed yet (the "
                         "--snakemake-arg targets or options stopped short of them); the same "
                         "command without them goes on with the search\n", round, missing);
      write_result();
      return kExitOk;
    }
    const std::map<std::string, const SweepPoint*> point_of_id = [&] {
      std::map<std::string, const SweepPoint*> m;
      for (const SweepPoint& p : points) m[p.id] = &p;
      return m;
    }();
    for (std::size_t k = 0; k < bisections.size(); ++k) {
      if (asked[k].empty()) continue;
      Bisection& b = bisections[k];
      json round_json = json::array();
      for (const auto& [v, id] : asked[k]) {
        b.verdicts[v] = point_verdict(s.dir, *point_of_id.at(id), q.verdict);
        round_json.push_back({{"value", v}, {"point", id}, {q.verdict, b.verdicts[v]}});
      }
      b.rounds.push_back(round_json);
      if (round == 0 && (side(b.verdicts[q.low]) || !side(b.verdicts[q.high]))) {
        fmt::print("flocsim sweep: {}{}: no threshold in [{}, {}]: {} = {} is {} and {} = {} is {}; "
                   "the search looks for one change of verdict ({} {} the threshold); widen the "
                   "bracket\n",
                   q.verdict, where(b), q.low, q.high, q.key, q.low, word(b.verdicts[q.low]), q.key,
                   q.high, word(b.verdicts[q.high]), q.verdict, q.true_above ? "above" : "below");
        b.done = true;
        b.result = {{"key", q.key}, {"found", false}, {"verdict", q.verdict}, {"rounds", b.rounds}};
        continue;
      }
      // The new bracket: the last value on the low side before the first on the high side.
      bool monotone = true, seen_high_side = false;
      std::optional<double> first_high;
      double last_low = q.low;
      for (const auto& [v, f] : b.verdicts) {
        if (side(f)) {
          if (!first_high) first_high = v;
          seen_high_side = true;
        } else {
          if (seen_high_side) monotone = false;
          if (!first_high) last_low = v;
        }
      }
      b.bracket = {last_low, *first_high};
      if (!monotone)
        fmt::print(stderr, "flocsim sweep: warning: {}{}: the verdicts along {} change more than "
                           "once; the bracket kept is the lowest change\n", q.verdict, where(b), q.key);
      if (b.bracket.high - b.bracket.low < q.width) finish(b);
    }
    write_result();
  }
  write_result();
  return kExitOk;
}

int run(const SweepOptions& o) {
  const Sweep sweep = load_sweep(o.sweep);  // every point resolved before anything is written
  RunSettings s;
  s.dir = o.dir;
  s.workflow = o.workflow.empty() ? std::string(FLOCSIM_SOURCE_DIR) + "/workflow/Snakefile" : o.workflow;
  s.slurm = o.slurm;
  s.profile = o.profile.empty() ? std::string(FLOCSIM_SOURCE_DIR) + "/workflow/profiles/slurm" : o.profile;
  s.cores = o.cores;
  s.jobs = o.jobs;
  s.allow_mixed = o.allow_mixed_versions;
  s.snakemake_args = o.snakemake_args;
  if (!fs::is_regular_file(s.workflow)) throw UsageError("no workflow at " + s.workflow + " (--workflow)");
  if (s.slurm && !fs::is_regular_file(fs::path(s.profile) / "config.yaml"))
    throw UsageError("no Snakemake profile (config.yaml) in " + s.profile + " (--profile)");
  if (s.slurm && !on_path("sbatch"))
    throw UsageError("--slurm: sbatch is not on PATH (is this a Slurm submit host?)");
  fs::create_directories(s.dir);
  const DirectoryLock lock(s.dir);
  if (sweep.search) return search(sweep, s);
  prepare_runs(s.dir, sweep.points, s.allow_mixed);
  write_file(s.dir / kPlanFile, plan_json(sweep, sweep.points, s.allow_mixed).dump(1) + "\n");
  const int status = call_snakemake(s);
  if (status != 0) {
    fmt::print(stderr, "flocsim sweep: snakemake stopped (status {}); finished runs are kept and "
               "the same command resumes the sweep\n", status);
    return status >= 128 ? status : kExitRunFailure;
  }
  return kExitOk;
}

int report(const SweepOptions& o) {
  const fs::path script = o.workflow.empty()
                              ? fs::path(FLOCSIM_SOURCE_DIR) / "workflow/scripts/sweep_report.py"
                              : fs::path(o.workflow).parent_path() / "scripts/sweep_report.py";
  const fs::path table = fs::path(o.dir) / "sweep.csv";
  if (!fs::exists(table)) throw UsageError(table.string() + " does not exist (run the sweep first)");
  std::vector<std::string> argv{"/usr/bin/python3", script.string(), table.string()};
  if (!o.map.empty()) argv.insert(argv.end(), {"--map", o.map});
  if (!o.curve.empty()) argv.insert(argv.end(), {"--curve", o.curve});
  if (!o.report_json.empty()) argv.insert(argv.end(), {"--report", o.report_json});
  const int status = spawn(argv);
  return status == 0 ? kExitOk : status == 2 ? kExitBadInput : kExitRunFailure;
}

// ---- status ------------------------------------------------------------------------------------

// Whether another process holds an exclusive flock on `path` now (a shared one does not
// conflict with the shared lock tried here); false if the file does not exist.
bool exclusively_locked(const fs::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;
  const bool held = ::flock(fd, LOCK_SH | LOCK_NB) != 0 && errno == EWOULDBLOCK;
  ::close(fd);  // drops the shared lock if it was taken
  return held;
}

// Whether a `sweep run` (DirectoryLock) holds DIR now.
bool sweep_running(const fs::path& dir) { return exclusively_locked(dir / ".sweep.lock"); }

// Whether a writer has `trajectory` open now: flocsim's writer holds an exclusive flock on it
// while the file is open (io/journaled_file.h).
bool trajectory_being_written(const fs::path& trajectory) { return exclusively_locked(trajectory); }

// The last progress line of a run's log (`flocsim run`: "strain X / Y (P%), R steps/s, ETA T"),
// lines ended by '\n' or, on a terminal, '\r'.
struct RunProgress {
  double strain = 0.0, target = 0.0, steps_per_s = 0.0;
  std::string eta;
};
std::optional<RunProgress> last_progress(const fs::path& log) {
  std::ifstream in(log, std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream text;
  text << in.rdbuf();
  static const std::regex line(
      R"(strain ([0-9.eE+-]+) / ([0-9.eE+-]+) \([0-9]+%\), ([0-9.eE+-]+) steps/s, ETA ([^,\r\n]+))");
  std::optional<RunProgress> last;
  const std::string all = text.str();
  for (auto it = std::sregex_iterator(all.begin(), all.end(), line); it != std::sregex_iterator(); ++it) {
    RunProgress p;
    p.strain = std::stod((*it)[1].str());
    p.target = std::stod((*it)[2].str());
    p.steps_per_s = std::stod((*it)[3].str());
    p.eta = (*it)[4].str();
    last = p;
  }
  return last;
}

// Seconds since `path` was last written; nullopt if it does not exist.
std::optional<double> seconds_since_written(const fs::path& path) {
  std::error_code ec;
  const auto written = fs::last_write_time(path, ec);
  if (ec) return std::nullopt;
  return std::chrono::duration<double>(fs::file_time_type::clock::now() - written).count();
}

std::string describe_age(double seconds) {
  if (seconds < 120) return fmt::format("{:.0f} s ago", seconds);
  if (seconds < 7200) return fmt::format("{:.0f} min ago", seconds / 60);
  return fmt::format("{:.1f} h ago", seconds / 3600);
}

// A half-way run's results so far (`sweep status --interim`): its trajectory and journal copied
// into a scratch folder, the trajectory first (a page the writer overwrites meanwhile has its
// committed bytes in the journal before it is overwritten), the copy rolled back to its last
// commit as after a crash (journaled_file.h), and analysed over the scene's window start or,
// while the run is short of it, over the last third of the strain reached, so that the numbers
// become the final ones as the run ends. A commit between the two copies can leave them
// inconsistent; the copy is then taken again. {"error": why} where no copy could be read.
json interim_results(const fs::path& trajectory) {
  std::string why = "no trajectory";
  for (int attempt = 0; attempt < 3 && fs::exists(trajectory); ++attempt) {
    const fs::path scratch = fs::temp_directory_path() /
                             fmt::format("flocsim-interim-{}-{}", ::getpid(), attempt);
    struct Remove {
      fs::path path;
      ~Remove() {
        std::error_code ec;
        fs::remove_all(path, ec);
      }
    } remove{scratch};
    H5E_auto2_t handler;
    void* data;
    H5Eget_auto2(H5E_DEFAULT, &handler, &data);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // a torn copy is retried, not printed
    try {
      fs::create_directories(scratch);
      const fs::path copy = scratch / "run.h5";
      fs::copy_file(trajectory, copy);
      const fs::path journal = journaled_file::journal_path(trajectory.string());
      std::error_code ec;
      fs::copy_file(journal, journaled_file::journal_path(copy.string()), ec);  // none: no writer
      journaled_file::recover(copy.string());
      const TrajectoryReader reader = TrajectoryReader::open(copy.string());
      if (reader.frames() < 2) throw TrajectoryError("fewer than two frames written yet");
      const Scene scene = parse_scene(reader.scene_text(), trajectory.string() + ":/parameters/scene");
      const double reached = reader.read_frame(reader.frames() - 1).strain;
      std::optional<double> from = scene.analysis.from_strain;
      if (from && *from > reached * 2.0 / 3.0) from.reset();  // the last third of what it reached
      const TrajectoryAnalysis a = analyze_trajectory(
          reader, AnalysisOptions{from, scene.analysis.bin_width, scene.analysis.g_threshold});
      H5Eset_auto2(H5E_DEFAULT, handler, data);
      std::string spans;
      for (int axis = 0; axis < 3; ++axis)
        if (a.largest_floc_spans[std::size_t(axis)]) spans += "xyz"[axis];
      return json{{"from_strain", a.from_strain},
                  {"to_strain", a.to_strain},
                  {"frames", a.frames},
                  {"g_001L", a.g_001L},
                  {"g_001L_pairs", a.g.pairs.front()},
                  {"g_001L_ideal_pairs", a.g.ideal_pairs.front()},
                  {"flocculated", a.flocculated},
                  {"n_c", a.n_c},
                  {"steady", a.n_c_plateau.steady},
                  {"largest_floc", a.floc_sizes.empty() ? 0 : a.floc_sizes.front()},
                  {"largest_floc_spans", spans}};
    } catch (const std::exception& e) {
      why = e.what();
    }
    H5Eset_auto2(H5E_DEFAULT, handler, data);
  }
  return json{{"error", why}};
}

std::string describe_interim(const json& i) {
  if (i.contains("error")) return "not readable now: " + i.at("error").get<std::string>();
  const std::string spans = i.at("largest_floc_spans").get<std::string>();
  return fmt::format("strain {:g}-{:g}: g(0.01L) {:.3g} ({} pairs, ideal gas {:.3g}): {} so far; "
                     "<n_c> {:.3g} ({}); largest floc {} fibers{}",
                     i.at("from_strain").get<double>(), i.at("to_strain").get<double>(),
                     i.at("g_001L").get<double>(), i.at("g_001L_pairs").get<long long>(),
                     i.at("g_001L_ideal_pairs").get<double>(),
                     i.at("flocculated").get<bool>() ? "flocculated" : "homogeneous",
                     i.at("n_c").get<double>(), i.at("steady").get<bool>() ? "steady" : "not steady",
                     i.at("largest_floc").get<int>(),
                     spans.empty() ? "" : ", joined to its own image along " + spans);
}

// `flocsim sweep status DIR`: each run of DIR/plan.json as done (run.json), failed (run.json
// "failed"), running or stopped half-way (started: a log or a trajectory, no run.json; running
// while its trajectory is being written), or waiting (nothing written yet); the points analysed;
// a search's bracket so far.
int status(const SweepOptions& o) {
  const fs::path dir = o.dir;
  const fs::path plan_path = dir / kPlanFile;
  if (!fs::exists(plan_path))
    throw UsageError(fmt::format("{} does not exist: {} is not a sweep directory (`flocsim sweep "
                                 "run SWEEP -o {}` makes one)", plan_path.string(), dir.string(),
                                 dir.string()));
  const json plan = read_json(plan_path);
  const bool running = sweep_running(dir);
  json runs = json::array();
  std::map<std::string, int> counts{{"done", 0}, {"failed", 0}, {"running", 0}, {"stopped", 0},
                                    {"waiting", 0}};
  int points_analysed = 0;
  for (const json& point : plan.at("points")) {
    const std::string point_id = point.at("id").get<std::string>();
    if (fs::exists(dir / "points" / (point_id + ".json"))) ++points_analysed;
    std::string values;
    for (const auto& [k, v] : point.at("values").items())
      values += fmt::format("{}{}={}", values.empty() ? "" : " ", k, v.get<std::string>());
    for (const json& run : point.at("runs")) {
      const std::string run_id = run.at("id").get<std::string>();
      const fs::path run_dir = dir / "runs" / run_id;
      json r{{"point", point_id}, {"run", run_id}, {"seed", run.at("seed")}, {"values", values}};
      const auto progress = last_progress(run_dir / "run.log");
      if (progress) {
        r["strain"] = progress->strain;
        r["strain_target"] = progress->target;
      }
      std::optional<double> age = seconds_since_written(run_dir / "run.h5");
      if (!age) age = seconds_since_written(run_dir / "run.log");
      if (age) r["written_s_ago"] = *age;
      std::string state;
      if (fs::exists(run_dir / "run.json")) {
        const json done = read_json(run_dir / "run.json");
        state = done.value("failed", false) ? "failed" : "done";
        if (state == "failed") r["reason"] = done.value("reason", std::string("?"));
        if (done.contains("strain_reached")) r["strain"] = done.at("strain_reached");
      } else if (fs::exists(run_dir / "run.h5") || fs::exists(run_dir / "run.log")) {  // started
        // Running: its trajectory is being written, or, while a sweep holds DIR, it is about to
        // be (a log, no trajectory yet). A half-way run that the sweep has not come back to yet
        // is stopped.
        const bool live = trajectory_being_written(run_dir / "run.h5") ||
                          (running && !fs::exists(run_dir / "run.h5"));
        state = live ? "running" : "stopped";
        if (progress && live) {
          r["steps_per_s"] = progress->steps_per_s;
          r["eta"] = progress->eta;
        }
        if (o.interim) r["interim"] = interim_results(run_dir / "run.h5");
      } else {
        state = "waiting";
      }
      r["state"] = state;
      ++counts[state];
      runs.push_back(r);
    }
  }
  json search;
  if (fs::exists(dir / "search.json")) search = read_json(dir / "search.json");

  if (o.json) {
    json out{{"sweep", plan.value("sweep", std::string())},
             {"running", running},
             {"points", plan.at("points").size()},
             {"points_analysed", points_analysed},
             {"counts", counts},
             {"runs", runs}};
    if (!search.is_null()) out["search"] = search;
    fmt::print("{}\n", out.dump(1));
    return kExitOk;
  }
  fmt::print("sweep {} in {}: {}\n", plan.value("sweep", std::string("?")), dir.string(),
             running ? "a `flocsim sweep run` is working on it"
                     : "no `flocsim sweep run` holds it (the same command resumes it)");
  fmt::print("{} runs: {} done, {} failed, {} running, {} stopped half-way, {} waiting; {} of {} "
             "points analysed\n",
             runs.size(), counts["done"], counts["failed"], counts["running"], counts["stopped"],
             counts["waiting"], points_analysed, plan.at("points").size());
  fmt::print("{:<16}  {:>4}  {:<8}  {:>15}  {:<24}  {}\n", "run", "seed", "state", "strain",
             "progress", "values");
  for (const json& r : runs) {
    std::string strain;
    if (r.contains("strain") && !r.at("strain").is_null()) {
      strain = fmt::format("{:g}", r.at("strain").get<double>());
      if (r.contains("strain_target")) strain += fmt::format(" / {:g}", r.at("strain_target").get<double>());
    }
    std::string progress;
    if (r.contains("eta"))
      progress = fmt::format("{:.0f} steps/s, ETA {}", r.at("steps_per_s").get<double>(),
                             r.at("eta").get<std::string>());
    else if (r.at("state") == "failed")
      progress = r.at("reason").get<std::string>();
    else if (r.at("state") != "done" && r.contains("written_s_ago"))
      progress = "written " + describe_age(r.at("written_s_ago").get<double>());
    fmt::print("{:<16}  {:>4}  {:<8}  {:>15}  {:<24}  {}\n", r.at("run").get<std::string>(),
               r.at("seed").dump(), r.at("state").get<std::string>(), strain, progress,
               r.at("values").get<std::string>());
  }
  bool interim_header = false;
  for (const json& r : runs) {
    if (!r.contains("interim")) continue;
    if (!interim_header)
      fmt::print("so far (the half-way runs' trajectories, over the scene's window or the last "
                 "third of the strain reached):\n");
    interim_header = true;
    fmt::print("  {}  seed {}: {}\n", r.at("run").get<std::string>(), r.at("seed").dump(),
               describe_interim(r.at("interim")));
  }
  if (!search.is_null()) {
    const auto bracket = [](const json& s) {
      const std::string rounds = fmt::format("{} round{}", s.value("rounds", json::array()).size(),
                                             s.value("rounds", json::array()).size() == 1 ? "" : "s");
      if (s.contains("low") && s.contains("high"))
        return fmt::format("({:g}, {:g}] after {}{}", s.at("low").get<double>(),
                           s.at("high").get<double>(), rounds,
                           s.value("found", false) ? ", found" : "");
      return fmt::format("no threshold inside the search's ends after {}", rounds);
    };
    if (search.contains("searches")) {
      for (const json& one : search.at("searches"))
        fmt::print("search on {} at {}: {}\n", search.value("key", std::string("?")),
                   one.at("values").dump(), bracket(one));
    } else {
      fmt::print("search on {}: {}\n", search.value("key", std::string("?")), bracket(search));
    }
  }
  return kExitOk;
}

}  // namespace

CLI::App* add_sweep_command(CLI::App& cli, SweepOptions& o) {
  auto* sweep = cli.add_subcommand(
      "sweep", "Parameter sweeps: expand a sweep file into runs, run them with Snakemake (local "
               "cores or Slurm), collect one table, plot it.");
  sweep->require_subcommand(1);
  auto* expand_cmd = sweep->add_subcommand("expand", "List the runs of a sweep file with their ids");
  expand_cmd->add_option("sweep", o.sweep, "Sweep file (TOML); see sweeps/")->required()
      ->check(CLI::ExistingFile);
  expand_cmd->add_flag("--json", o.json, "Print the plan the workflow reads, as JSON");
  expand_cmd->callback([&o] { o.action = "expand"; });

  auto* run_cmd = sweep->add_subcommand(
      "run", "Run every point of a sweep through Snakemake; a stopped sweep resumes where it was "
             "(finished runs kept, a half-way run from its checkpoint)");
  run_cmd->add_option("sweep", o.sweep, "Sweep file (TOML)")->required()->check(CLI::ExistingFile);
  run_cmd->add_option("-o,--output", o.dir, "Sweep directory (runs, analyses, sweep.csv)")->required();
  auto* cores = run_cmd->add_option("--cores", o.cores, "Local cores for Snakemake")
                    ->check(CLI::Range(1, 1024))->capture_default_str();
  run_cmd->add_flag("--slurm", o.slurm, "Submit each run to Slurm with sbatch (the Slurm profile)")
      ->excludes(cores);
  run_cmd->add_option("--profile", o.profile, "Snakemake profile for --slurm (default: "
                                              "workflow/profiles/slurm)");
  run_cmd->add_option("--jobs", o.jobs, "With --slurm: jobs in the queue at once (default: the "
                                        "profile's)")->check(CLI::Range(1, 100000));
  run_cmd->add_option("--workflow", o.workflow, "Snakefile (default: workflow/Snakefile)");
  run_cmd->add_flag("--allow-mixed-versions", o.allow_mixed_versions,
                    "Keep runs that another engine version made in this directory");
  run_cmd->add_option("--snakemake-arg", o.snakemake_args,
                      "One more argument for snakemake (repeatable), e.g. --snakemake-arg=--dry-run")
      ->allow_extra_args(false);
  run_cmd->callback([&o] { o.action = "run"; });

  auto* collect_cmd = sweep->add_subcommand(
      "collect", "Write DIR/sweep.csv and DIR/sweep.json from the point analyses (the workflow's "
                 "last rule)");
  collect_cmd->add_option("dir", o.dir, "Sweep directory")->required()->check(CLI::ExistingDirectory);
  collect_cmd->add_flag("--partial", o.partial,
                        "An interim table of an unfinished sweep: leave out the points not "
                        "analysed yet (listed in sweep.json as missing_points)");
  collect_cmd->callback([&o] { o.action = "collect"; });

  auto* report_cmd = sweep->add_subcommand(
      "report", "Plots from DIR/sweep.csv alone: a map (filled = flocculated, open = homogeneous) "
                "and a metric with error bars against one key");
  report_cmd->add_option("dir", o.dir, "Sweep directory")->required()->check(CLI::ExistingDirectory);
  report_cmd->add_option("--map", o.map, "X,Y: the two keys of the map (default: the sweep file's "
                                         "[report] map, else the first two varied keys)");
  report_cmd->add_option("--curve", o.curve, "X,METRIC: a metric column against one key (default: "
                                             "[report] curve, else g_001L against the first key)");
  report_cmd->callback([&o] {
    o.action = "report";
    o.report_json = (fs::path(o.dir) / "sweep.json").string();
  });

  auto* status_cmd = sweep->add_subcommand(
      "status", "Where each run of a sweep directory stands: done, failed, running or stopped "
                "half-way (its strain, speed and ETA), or waiting; and a search's bracket so far");
  status_cmd->add_option("dir", o.dir, "Sweep directory")->required()->check(CLI::ExistingDirectory);
  status_cmd->add_flag("--json", o.json, "Print it as JSON");
  status_cmd->add_flag("--interim", o.interim,
                       "Also analyse each half-way run's trajectory so far: g(0.01L), the verdict, "
                       "<n_c> and the largest floc over the scene's window, or the last third of "
                       "the strain reached while the run is short of it");
  status_cmd->callback([&o] { o.action = "status"; });
  return sweep;
}

int sweep_command(const SweepOptions& o) {
  try {
    if (o.action == "expand") return expand(o);
    if (o.action == "run") return run(o);
    if (o.action == "collect") return collect(o.dir, o.partial);
    if (o.action == "report") return report(o);
    if (o.action == "status") return status(o);
  } catch (const SweepError& e) {
    fmt::print(stderr, "flocsim sweep: {}\n", e.what());
    return kExitBadInput;
  } catch (const UsageError& e) {
    fmt::print(stderr, "flocsim sweep: {}\n", e.what());
    return kExitBadInput;
  }
  return kExitBadInput;
}

}  // namespace flocsim::app
