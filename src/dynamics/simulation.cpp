#include "dynamics/simulation.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <tuple>
#include <random>
#include <stdexcept>

#include <fmt/format.h>

#include "dynamics/elastic.h"
#include "dynamics/friction.h"
#include "dynamics/neighbor_search.h"
#include "dynamics/segment_distance.h"
#include "model/fiber_geometry.h"

namespace flocsim {

void SegmentLoads::reset(int segments) {
  for (auto* term : {&elastic, &contact, &friction_kinetic, &joint, &friction_static})
    term->assign(segments, Vec6::Zero());
}

Simulation::Simulation(const Params& P, State initial, int threads)
    : P_(P), s_(std::move(initial)), threads_(std::max(1, threads)), step_dt_(P.spec.dt) {
  if (s_.fiber_lengths() != P_.fiber_lengths())
    throw std::invalid_argument(fmt::format(
        "the state's fibers ({} of them, {} segments) are not those of the parameters ({}, {})",
        s_.fibers(), s_.segments(), P_.N_fib, P_.total_segments()));
  pool_ = std::make_unique<WorkerPool>(threads_);
  for (int t = 0; t < threads_; ++t) solvers_.push_back(std::make_unique<RowSystemSolver>());
  resolve_seconds_.assign(threads_, 0.0);
  finder_ = std::make_unique<NeighborSearch>(P_, *pool_);
  contacts_of_fiber_.resize(s_.fibers());
  // The law's least value over the contact range, on a grid fine enough that the floor is within
  // ~1e-7 of the depth of the attraction well (its width is ~1/sqrt(a_A) = 0.17 b).
  constexpr int kFloorSamples = 4096;
  for (int k = 0; k <= kFloorSamples; ++k)
    normal_floor_ = std::min(normal_floor_, normal_force(P_, P_.h_c * k / kFloorSamples));
}

Simulation::~Simulation() = default;

namespace {
using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}
}  // namespace

bool Simulation::interrupt_requested() const {
  if (!interrupt_ || interrupt_->load(std::memory_order_relaxed) == 0) return false;
  const std::int64_t now =
      std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch()).count();
  std::int64_t seen = -1;
  if (interrupt_seen_ns_.compare_exchange_strong(seen, now)) seen = now;  // first sighting
  return static_cast<double>(now - seen) >= 1e9 * interrupt_grace_;
}

StageTimes Simulation::stage_times() const {
  StageTimes t = times_;
  for (const auto& solver : solvers_) {
    t.sparse.pattern += solver->times().pattern;
    t.sparse.assembly += solver->times().assembly;
    t.sparse.factorization += solver->times().factorization;
    t.sparse.iteration += solver->times().iteration;
  }
  for (double seconds : resolve_seconds_) t.coulomb_resolves += seconds;
  return t;
}

void Simulation::reset_stage_times() {
  times_ = {};
  for (auto& solver : solvers_) solver->reset_times();
  resolve_seconds_.assign(threads_, 0.0);
}

void Simulation::step() {
  if (s_.step % ClusterFactorization::kEpochSteps == 0)
    for (auto& entry : factorization_of_cluster_) entry.second.start_epoch();
  const double dt = P_.spec.dt;
  const double strain_after = static_cast<double>(s_.step + 1) * dt;
  const auto restart = [&] {
    step_dt_ = dt;
    taken_substeps_ = 0;
    worst_taken_approach_ = 0.0;
    worst_joint_correction_ = worst_rotation_ = 0.0;
    worst_correction_segment_ = worst_rotation_segment_ = -1;
  };
  restart();
  split_ = false;
  step_start_ = s_;
  int retries = 0;
  try {
    evaluate();
    advance(dt, s_.strain, strain_after, 0);
    // A joint opened too far (or NaN): the step again from its start, in equal substeps.
    for (const int n : {4, kMaxSubsteps}) {
      if (worst_joint_correction_ <= kRetryJointOpening * P_.l) break;
      ++retries;
      s_ = step_start_;
      restart();
      take_in_substeps(n, dt, step_start_.strain, strain_after, 0);
    }
  } catch (const StepInterrupted&) {
    if (split_) s_ = step_start_;  // some substeps were taken
    step_dt_ = dt;
    throw;
  }
  step_dt_ = dt;
  diag_.substeps = taken_substeps_;
  diag_.retries = retries;
  diag_.max_approach_per_step = worst_taken_approach_;
  diag_.max_joint_correction = worst_joint_correction_;
  diag_.max_correction_segment = worst_correction_segment_;
  diag_.max_rotation_per_step = worst_rotation_;
  diag_.max_rotation_segment = worst_rotation_segment_;
  ++s_.step;
}

// Contacts are found at the start of a (sub)step only, so a pair must not cross much of the
// contact range within one: a (sub)step whose solved velocities would close some gap by more
// than max_approach h_c is taken as n equal substeps instead, each found and solved afresh and
// checked in the same way (to kMaxSubstepDepth levels). The velocities give the gap's rate at the
// contact point only; two nearly parallel segments held by a stuck contact pivot about it, and
// the gap closes elsewhere along them (the closest point then jumps along the pair): Fig. 3(a)
// at gammadot dt = 2e-3 had two segments 3 degrees apart close 0.4 b a step while n.du dt at
// their contact point was 0.05 b, and go 1.3 b into each other. So the (sub)step is also checked
// after it is taken, by the gaps themselves, and taken again in substeps if they closed too far.
void Simulation::advance(double dt, double strain_before, double strain_after, int depth) {
  const double limit = P_.spec.max_approach * P_.h_c;
  const double approach = diag_.max_approach_per_step;
  const bool may_split = limit > 0.0 && depth < kMaxSubstepDepth;
  if (may_split && approach > limit) {
    const int n = static_cast<int>(std::min<double>(kMaxSubsteps, std::ceil(approach / limit)));
    take_in_substeps(n, dt, strain_before, strain_after, depth);
    return;
  }
  if (!may_split) {
    ++taken_substeps_;
    worst_taken_approach_ = std::max(worst_taken_approach_, approach);
    integrate(dt, strain_after);
    return;
  }
  // The step's own start is step_start_ already (step() calls this at depth 0 only from it).
  const State& start =
      depth == 0 ? step_start_ : (substep_start_[static_cast<std::size_t>(depth - 1)] = s_);
  const double joint_before = worst_joint_correction_, rotation_before = worst_rotation_;
  const int joint_segment_before = worst_correction_segment_;
  const int rotation_segment_before = worst_rotation_segment_;
  integrate(dt, strain_after);
  const GapClosure closure = gap_closure(dt);
  const double unpredicted_limit = kUnpredictedClosure * P_.h_c;
  if (closure.closed > limit || closure.unpredicted > unpredicted_limit) {
    s_ = start;  // this evaluation's contacts and velocities are those of `start`
    worst_joint_correction_ = joint_before;
    worst_rotation_ = rotation_before;
    worst_correction_segment_ = joint_segment_before;
    worst_rotation_segment_ = rotation_segment_before;
    const double ratio = std::max(closure.closed / limit, closure.unpredicted / unpredicted_limit);
    const int n = static_cast<int>(std::min<double>(kMaxSubsteps, std::ceil(ratio)));
    take_in_substeps(n, dt, strain_before, strain_after, depth);
    return;
  }
  ++taken_substeps_;
  worst_taken_approach_ = std::max({worst_taken_approach_, approach, closure.closed});
}

Simulation::GapClosure Simulation::gap_closure(double dt) const {
  const LeesEdwardsBox now = box();
  GapClosure out;
  for (const Contact& c : contacts_) {
    // The separation of b's image from a at the start is G_a - G_b; the same image now is that
    // plus the pair's relative move, the one lattice vector off it that the minimum image of
    // the difference removes (a fiber wrapped into the box, the sheared faces' offset).
    const Vec3 before = c.G_a - c.G_b;
    const Vec3 d = before + now.minimum_image(s_.r[c.seg_b] - s_.r[c.seg_a] - before);
    const double gap = spherocylinder_contact(s_.r[c.seg_a], axis(s_.q[c.seg_a]), P_.l,
                                              s_.r[c.seg_a] + d, axis(s_.q[c.seg_b]), P_.l)
                           .gap;
    const double closed = c.h - gap, predicted = -dt * c.n.dot(contact_relative_velocity(c, now));
    out.closed = std::max(out.closed, closed);
    out.unpredicted = std::max(out.unpredicted, closed - predicted);
  }
  return out;
}

// The (sub)step of dt from strain_before to strain_after as n equal substeps, each found,
// solved and advanced (split again if it must be) afresh.
void Simulation::take_in_substeps(int n, double dt, double strain_before, double strain_after,
                                  int depth) {
  split_ = true;
  for (int j = 0; j < n; ++j) {
    step_dt_ = dt / n;
    evaluate();
    const double end = j + 1 == n ? strain_after
                                  : strain_before + (strain_after - strain_before) * (j + 1) / n;
    advance(dt / n, s_.strain, end, depth + 1);
  }
}

void Simulation::integrate(double dt, double strain_after) {
  const auto t0 = Clock::now();
  switch (P_.spec.integrator) {
    case Integrator::euler: integrate_euler(dt, strain_after); break;
    case Integrator::heun: integrate_heun(dt, strain_after); break;
  }
  wrap();
  // NaN counts as the largest.
  if (!(diag_.max_joint_correction <= worst_joint_correction_)) {
    worst_joint_correction_ = diag_.max_joint_correction;
    worst_correction_segment_ = diag_.max_correction_segment;
  }
  if (!(diag_.max_rotation_per_step <= worst_rotation_)) {
    worst_rotation_ = diag_.max_rotation_per_step;
    worst_rotation_segment_ = diag_.max_rotation_segment;
  }
  times_.integrate += seconds_since(t0);
}

void Simulation::evaluate() {
  const int n = s_.segments();
  loads_.reset(n);
  M_.resize(n);
  V_inf_.resize(n);
  V_.resize(n);
  diag_ = {};
  auto t0 = Clock::now();
  find_contacts();
  times_.find_contacts += seconds_since(t0);
  t0 = Clock::now();
  add_contact_forces();
  add_bending();
  times_.loads += seconds_since(t0);
  t0 = Clock::now();
  solve_constraints();
  times_.solve += seconds_since(t0);
}

long Simulation::candidate_list_rebuilds() const { return finder_->rebuilds(); }

void Simulation::find_contacts() {
  finder_->find(s_, box(), contacts_);
  for (auto& list : contacts_of_fiber_) list.clear();
  for (int c = 0; c < static_cast<int>(contacts_.size()); ++c) {
    Contact& k = contacts_[c];
    k.F_N = normal_force(P_, k.h);
    k.k = normal_stiffness(P_, k.h);
    // Every contact starts stuck; without any friction the rows would only be released again.
    k.stuck = P_.spec.mu_stat > 0.0 || P_.spec.mu_kin > 0.0;
    k.friction.setZero();
    const int fa = s_.fiber_of(k.seg_a), fb = s_.fiber_of(k.seg_b);
    contacts_of_fiber_[fa].push_back(c);
    if (fb != fa) contacts_of_fiber_[fb].push_back(c);
  }
  diag_.contacts = static_cast<int>(contacts_.size());
}

namespace {
// A normal force F_N of contact c (> 0 repulsive: -F_N n on a at G_a, +F_N n on b at G_b).
void add_normal_load(const Contact& c, double F_N, std::vector<Vec6>& loads) {
  const Vec3 F_a = -F_N * c.n;
  loads[c.seg_a].head<3>() += F_a;
  loads[c.seg_a].tail<3>() += c.G_a.cross(F_a);
  loads[c.seg_b].head<3>() -= F_a;
  loads[c.seg_b].tail<3>() -= c.G_b.cross(F_a);
}
}  // namespace

void Simulation::add_contact_forces() {
  for (const Contact& c : contacts_) add_normal_load(c, c.F_N, loads_.contact);
}

void Simulation::add_bending() {
  bending_torque_.assign(s_.segments(), Vec3::Zero());
  add_bending_torques(P_, s_, bending_torque_);
  for (int i = 0; i < s_.segments(); ++i) loads_.elastic[i].tail<3>() = bending_torque_[i];
}

void Simulation::set_free_velocity(int seg) {
  const Vec6 f = loads_.elastic[seg] + loads_.contact[seg] + loads_.friction_kinetic[seg];
  V_[seg] = V_inf_[seg] + apply_mobility(M_[seg], f);
}

Vec3 Simulation::contact_relative_velocity(const Contact& c, const LeesEdwardsBox& box) const {
  const Vec3 u_a = V_[c.seg_a].head<3>() + V_[c.seg_a].tail<3>().cross(c.G_a);
  const Vec3 u_b = V_[c.seg_b].head<3>() + V_[c.seg_b].tail<3>().cross(c.G_b) +
                   box.image_velocity(c.nz);
  return u_b - u_a;
}

Vec3 Simulation::contact_slip_velocity(const Contact& c) const {
  const Vec3 du = contact_relative_velocity(c, box());
  return du - du.dot(c.n) * c.n;  // tangential part
}

// Passes that linearise a contact's repulsion again about its predicted end gap before the floor
// takes over (Simulation::solve_cluster); Newton's method on the exponential converges in a few.
constexpr int kMaxRelinearizations = 20;

// A contact joins its fibers' solves when a row of its own (implicit normal force, stuck
// friction) or its kinetic friction ties their velocities together.
bool Simulation::couples(int c) const {
  return normal_row_[c] >= 0 || contacts_[c].stuck || P_.spec.mu_kin > 0.0;
}

void Simulation::solve_constraints() {
  const double dt = step_dt_;

  // Joint rows of every fiber, contiguous per fiber (written by each cluster's thread below,
  // with the mobilities of its segments), then the rows of the contacts.
  // Fiber f's rows start at rows_per_joint (joints before f) (Simulation::joint_rows_of).
  const int rpj = rows_per_joint(P_);
  rows_.resize(static_cast<std::size_t>(rpj) * (s_.segments() - s_.fibers()));
  joint_rows_ = static_cast<int>(rows_.size());
  const LeesEdwardsBox b = box();
  const int ncontacts = static_cast<int>(contacts_.size());
  contact_row_.assign(ncontacts, -1);
  normal_row_.assign(ncontacts, -1);
  explicit_F_N_.resize(ncontacts);
  normal_released_.assign(ncontacts, 0);
  relinearized_.assign(ncontacts, 0);
  linearized_at_.assign(ncontacts, 0.0);
  holding_force_.assign(ncontacts, Vec3::Zero());
  kinetic_direction_.assign(ncontacts, Vec3::Zero());
  release_F_N_.assign(ncontacts, 0.0);
  for (int c = 0; c < ncontacts; ++c) {
    const Contact& k = contacts_[c];
    explicit_F_N_[c] = k.F_N;
    if (k.k > 0.0) {
      normal_row_[c] = static_cast<int>(rows_.size());
      append_normal_contact_row(k, b, dt, rows_);
    }
    if (k.stuck) {
      contact_row_[c] = static_cast<int>(rows_.size());
      append_stuck_contact_rows(k, b, rows_);
    }
  }
  lambda_.assign(rows_.size(), 0.0);

  // Clusters: fibers connected by contacts that couple their solves (union–find).
  const int nf = s_.fibers();
  std::vector<int> parent(nf);
  std::iota(parent.begin(), parent.end(), 0);
  auto root = [&](int f) {
    while (parent[f] != f) f = parent[f] = parent[parent[f]];
    return f;
  };
  for (int c = 0; c < ncontacts; ++c) {
    if (!couples(c)) continue;
    const int ra = root(s_.fiber_of(contacts_[c].seg_a)), rb = root(s_.fiber_of(contacts_[c].seg_b));
    if (ra != rb) parent[std::max(ra, rb)] = std::min(ra, rb);
  }
  std::vector<std::vector<int>> clusters;
  std::vector<int> cluster_of_root(nf, -1);
  for (int f = 0; f < nf; ++f) {
    const int r = root(f);
    if (cluster_of_root[r] < 0) {
      cluster_of_root[r] = static_cast<int>(clusters.size());
      clusters.emplace_back();
    }
    clusters[cluster_of_root[r]].push_back(f);
  }

  // Largest clusters first so that threads finish together. Each cluster writes only its own
  // segments, rows and contacts: the result does not depend on the thread count.
  const int nc = static_cast<int>(clusters.size());
  std::vector<int> order(nc);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](int x, int y) { return clusters[x].size() > clusters[y].size(); });
  // Each cluster keeps its factorisation under its first fiber (set up here, serially, so the
  // parallel loop only reads the map); a cluster is solved by one thread, so what it reuses
  // does not depend on which.
  ++evaluations_;
  std::vector<ClusterFactorization*> cache(nc, nullptr);
  for (int k = 0; k < nc; ++k)
    if (clusters[k].size() > 1 || !contacts_of_fiber_[clusters[k][0]].empty()) {
      cache[k] = &factorization_of_cluster_[clusters[k][0]];
      cache[k]->last_evaluation = evaluations_;
      cache[k]->factorizations = cache[k]->cg_iterations = 0;  // counted for this evaluation
      cache[k]->factorizations_new_pattern = cache[k]->factorizations_new_epoch = 0;
      cache[k]->factorizations_stale = 0;
    }
  std::erase_if(factorization_of_cluster_,
                [&](const auto& entry) { return entry.second.last_evaluation != evaluations_; });
  std::vector<CoulombPasses> passes(nc);
  std::vector<int> failures(nc, 0);
  // Work items: each cluster of several fibers alone, lone fibers (the last of `order`, in fiber
  // order) in runs of kLoneFibersPerItem, so that neighbouring fibers share a thread and fewer
  // cache lines of the per-segment arrays go back and forth between the cores (fig3c on 2
  // threads: 1165 -> 1265 steps/s; bench/README.md, "Threads").
  constexpr int kLoneFibersPerItem = 4;
  static_assert(kLoneFibersPerItem <= BandCholesky::kMaxTogether);
  std::vector<std::pair<int, int>> items;  // [begin, end) of `order`
  for (int k = 0; k < nc;) {
    int end = k + 1;
    if (clusters[order[k]].size() == 1)
      while (end < nc && end - k < kLoneFibersPerItem && clusters[order[end]].size() == 1) ++end;
    items.emplace_back(k, end);
    k = end;
  }
  pool_->for_each(static_cast<int>(items.size()), 1, [&](int item, int thread) {
    // The item's lone fibers without contacts (bare chains of one length) are solved together
    // (RowSystemSolver::solve_chains: the same numbers as one by one).
    int chain_first_row[kLoneFibersPerItem], chain_cluster[kLoneFibersPerItem];
    int chain_count = 0, chain_segments = 0;
    for (int k = items[item].first; k < items[item].second; ++k) {
      const int cluster = order[k];
      if (interrupt_requested()) return;
      for (int f : clusters[cluster]) {
        write_joint_rows(P_, s_, f, dt,
                         rows_.data() + static_cast<std::size_t>(rpj) * s_.joints_before(f));
        for (int i = s_.first_segment(f); i < s_.end_segment(f); ++i) {
          const Vec3 p = axis(s_.q[i]);
          M_[i] = segment_mobility(P_, p);
          V_inf_[i] = free_segment_velocity(P_, s_.r[i], p);
          set_free_velocity(i);
        }
      }
      const int f = clusters[cluster][0];
      if (!cache[cluster] && s_.segments_of(f) > 1 &&
          (chain_count == 0 || s_.segments_of(f) == chain_segments)) {
        chain_first_row[chain_count] = rpj * s_.joints_before(f);
        chain_cluster[chain_count++] = cluster;
        chain_segments = s_.segments_of(f);
        continue;
      }
      if (!solve_cluster(clusters[cluster], thread, cache[cluster], passes[cluster]))
        failures[cluster] = 1;
    }
    if (chain_count == 0) return;
    bool ok[kLoneFibersPerItem];
    solvers_[thread]->solve_chains(rows_, chain_first_row, chain_count,
                                   rpj * (chain_segments - 1), M_, V_, lambda_, 2 * rpj - 1, ok);
    for (int c = 0; c < chain_count; ++c)
      if (!ok[c]) failures[chain_cluster[c]] = 1;
  });

  if (interrupt_requested())
    throw StepInterrupted(fmt::format("interrupted during step {}", s_.step + 1));
  for (int k = 0; k < nc; ++k) {
    diag_.coulomb_iterations += passes[k].total();
    diag_.coulomb_release_passes += passes[k].release;
    diag_.coulomb_normal_passes += passes[k].normal;
    diag_.coulomb_direction_passes += passes[k].direction;
    diag_.kinetic_reaiming_passes = std::max(diag_.kinetic_reaiming_passes, passes[k].reaiming);
    diag_.solver_failures += failures[k];
    if (cache[k]) {
      diag_.factorizations += static_cast<int>(cache[k]->factorizations);
      diag_.factorizations_new_pattern += static_cast<int>(cache[k]->factorizations_new_pattern);
      diag_.factorizations_new_epoch += static_cast<int>(cache[k]->factorizations_new_epoch);
      diag_.factorizations_stale += static_cast<int>(cache[k]->factorizations_stale);
      diag_.cg_iterations += static_cast<int>(cache[k]->cg_iterations);
    }
    if (clusters[k].size() > 1) {
      ++diag_.clusters;
      diag_.largest_cluster = std::max(diag_.largest_cluster, static_cast<int>(clusters[k].size()));
    }
  }

  // Loads of the constraint rows, by term: joints and implicit bending increments (the joint
  // rows with an absolute compliance), implicit normal increments (the contact rows with one),
  // static friction.
  for (int r = 0; r < static_cast<int>(rows_.size()); ++r) {
    const bool compliant = rows_[r].compliance > 0.0;
    auto& term = r < joint_rows_ ? (compliant ? loads_.elastic : loads_.joint)
                 : compliant     ? loads_.contact
                                 : loads_.friction_static;
    term[rows_[r].seg_a] += lambda_[r] * rows_[r].J_a;
    term[rows_[r].seg_b] += lambda_[r] * rows_[r].J_b;
  }
  for (int k = 0; k < ncontacts; ++k) {
    const Contact& c = contacts_[k];
    (c.stuck ? diag_.stuck : diag_.sliding)++;
    if (!c.stuck && P_.spec.mu_kin * std::abs(release_F_N_[k]) > holding_force_[k].norm())
      ++diag_.kinetic_over_holding;
    diag_.max_approach_per_step =
        std::max(diag_.max_approach_per_step, -dt * c.n.dot(contact_relative_velocity(c, b)));
  }
  for (char held : normal_released_) diag_.normal_floor_binds += held;
  for (char relinearizations : relinearized_)
    diag_.normal_relinearized += relinearizations > 0 ? 1 : 0;
}

bool Simulation::solve_cluster(const std::vector<int>& fibers, int thread,
                               ClusterFactorization* cache, CoulombPasses& passes) {
  RowSystemSolver& solver = *solvers_[thread];
  const int rpj = rows_per_joint(P_);
  std::vector<int> cluster_contacts;  // contacts whose friction this cluster decides
  for (int f : fibers)
    for (int c : contacts_of_fiber_[f])
      if (couples(c) && s_.fiber_of(contacts_[c].seg_a) == f) cluster_contacts.push_back(c);
  // By segment pair, so that a cluster keeping its contacts keeps its row order from step to
  // step (the sparse solver then reuses its symbolic factorisation).
  std::sort(cluster_contacts.begin(), cluster_contacts.end(), [&](int x, int y) {
    const Contact &a = contacts_[x], &b = contacts_[y];
    return std::tie(a.seg_a, a.seg_b, x) < std::tie(b.seg_a, b.seg_b, y);
  });

  const double mu_kin = P_.spec.mu_kin;
  // contact.kinetic_law = "no_reversal": a stuck contact that mu_kin |F_N| would hold stays
  // stuck, its rows kept, so its bound is max(mu_stat, mu_kin) |F_N| (friction.h).
  const double mu_hold = P_.spec.kinetic_law == KineticLaw::no_reversal
                             ? std::max(P_.spec.mu_stat, mu_kin)
                             : P_.spec.mu_stat;
  std::vector<int> row_ids;
  Clock::time_point first_pass_end;  // re-solves are timed from here (StageTimes)
  // Whether the rows differ from the last solve's only by rows made dead since (the solver then
  // patches the matrix it assembled; a Newton pass changes a live row, so it assembles anew).
  bool rows_only_released = false;
  // A sliding contact's kinetic force of Eq. 7 along its current direction; whether it changed.
  const auto set_kinetic_force = [&](int c) {
    const Vec3 F = kinetic_friction_force(mu_kin, release_F_N_[c], kinetic_direction_[c]);
    const bool changed = (F - contacts_[c].friction).norm() > 1e-6 * (1e-12 + F.norm());
    contacts_[c].friction = F;
    return changed;
  };
  for (;;) {
    if (interrupt_requested()) return true;  // solve_constraints throws once all have stopped
    row_ids.clear();
    for (int f : fibers) {
      const int first_row = rpj * s_.joints_before(f), rows = rpj * (s_.segments_of(f) - 1);
      for (int k = 0; k < rows; ++k) row_ids.push_back(first_row + k);
    }
    for (int c : cluster_contacts) {
      if (normal_row_[c] >= 0) row_ids.push_back(normal_row_[c]);
      if (contact_row_[c] >= 0) {  // released contacts keep theirs as dead rows
        row_ids.push_back(contact_row_[c]);
        row_ids.push_back(contact_row_[c] + 1);
      }
    }
    const bool chain = fibers.size() == 1 &&
                       row_ids.size() == static_cast<std::size_t>(rpj) * (s_.segments_of(fibers[0]) - 1);
    if (!solver.solve(rows_, row_ids, M_, V_, lambda_, chain ? 2 * rpj - 1 : -1, cache,
                      rows_only_released))
      return false;
    rows_only_released = true;

    // Normal floor: a contact whose implicit normal force ends the step below normal_floor_
    // (tensile, without attraction) drops its row for the step and carries the floor as a known
    // force instead, as the Coulomb law releases a stuck contact; without the floor a pair pulled
    // apart would stick by a tensile force and carry friction through |F_N|, an adhesion that
    // the model does not have.
    // Coulomb law (Eq. 7): a stuck contact over mu_stat |F_N| slides with mu_kin |F_N| (F_N of
    // the solve that released it), first along its static force (the direction of impending
    // slip), then along its solved slip while that keeps a positive component along the
    // impending slip (friction.h).
    // released: a row changed (friction_released: a stuck contact's, by the Coulomb law).
    bool released = false, friction_released = false, redirected = false;
    for (int c : cluster_contacts) {
      Contact& k = contacts_[c];
      const int normal = normal_row_[c];
      if (normal_released_[c]) {
        k.F_N = normal_floor_;
      } else {
        k.F_N = explicit_F_N_[c] + (normal >= 0 ? lambda_[normal] : 0.0);
        const bool newton = relinearized_[c] > 0;
        // (<=: a pair overlapping deeply cancels F e^(a |h|) to exactly 0 in the first solve.)
        if (normal >= 0 && (newton || k.F_N <= normal_floor_) && P_.spec.attraction == 0.0 &&
            relinearized_[c] < kMaxRelinearizations) {
          // The repulsion F(h) = F e^(-a h) linearised about the start gap h ends the step
          // tensile once the solve separates the pair by more than F/k = 1/a, where the law's own
          // force at the end gap stays repulsive; for a pair that overlaps (h < 0) and so carries
          // e^(a |h|) F, dropping it to the floor would let the pair move on into each other
          // unopposed, step after step (a 7-segment fiber of fig3a_bimodal went 1.5 b into
          // another in 15 steps and its cluster then blew up). Newton's method on the
          // backward-Euler force instead: the row is the law linearised about a gap h*,
          // F_end = F(h*) - k(h*) (h + dt n.du - h*), and each pass moves h* to where the law
          // gives the solved end force (h* = F^-1(F_end): Newton in log F, which converges in a
          // few passes where the tangent's own zero would advance by only 1/a a pass), or, while
          // the solved force is tensile, to the end gap the solve predicts. It stops when h*
          // moves by less than 1e-9 b.
          ConstraintRow& row = rows_[normal];
          const double k_row = 1.0 / (row.compliance * step_dt_);
          const double h_end = k.h - lambda_[normal] / k_row;  // dh = dt n.du = -lambda / k
          // Beyond the contact range the force is irrelevant to the step (the pair is dropped at
          // the next search); capping h* there keeps k(h*) far from underflow.
          const double h_next =
              std::min(k.F_N > 0.0 ? repulsion_gap(P_, k.F_N) : h_end, P_.h_c + 1.0);
          if (!newton || std::abs(h_next - linearized_at_[c]) > 1e-9) {
            const double k_next = normal_stiffness(P_, h_next);
            const double F_start = normal_force(P_, h_next) + k_next * (h_next - k.h);
            add_normal_load(k, F_start - explicit_F_N_[c], loads_.contact);
            explicit_F_N_[c] = F_start;
            row.compliance = 1.0 / (k_next * step_dt_);
            lambda_[normal] = 0.0;
            k.F_N = F_start;
            linearized_at_[c] = h_next;
            ++relinearized_[c];
            released = true;
            rows_only_released = false;
          }
        } else if (normal >= 0 && k.F_N < normal_floor_) {  // attraction, or Newton gave up
          normal_released_[c] = 1;
          rows_[normal] = dead_row(rows_[normal].seg_a, rows_[normal].seg_b);
          lambda_[normal] = 0.0;
          add_normal_load(k, normal_floor_ - explicit_F_N_[c], loads_.contact);
          k.F_N = normal_floor_;
          released = true;
        }
      }
      if (k.stuck) {
        const int r = contact_row_[c];
        k.friction = static_friction_force(rows_[r], rows_[r + 1], lambda_[r], lambda_[r + 1]);
        if (k.friction.norm() > static_friction_limit(mu_hold, k.F_N)) {
          k.stuck = false;
          lambda_[r] = lambda_[r + 1] = 0.0;
          // Dead rows: unit diagonal, no coupling, zero right-hand side, so lambda = 0 and the
          // cluster's pattern (and its symbolic factorisation) stays the same.
          for (ConstraintRow* row : {&rows_[r], &rows_[r + 1]}) *row = dead_row(row->seg_a, row->seg_b);
          holding_force_[c] = k.friction;
          kinetic_direction_[c] = k.friction.normalized();
          release_F_N_[c] = k.F_N;
          k.friction = kinetic_friction_force(mu_kin, k.F_N, k.friction);
          released = friction_released = true;
        }
      } else if (mu_kin > 0.0) {
        // |F_N| of the releasing solve, or the floor once it binds (friction.h).
        if (normal_released_[c]) release_F_N_[c] = normal_floor_;
        if (set_kinetic_force(c)) redirected = true;
      }
    }
    // The sliding contacts' kinetic forces are re-aimed only by a solve that changed no row: the
    // releases and the Newton passes of the normal rows converge first, at fixed directions, and
    // then at most kMaxDirectionPasses passes re-aim them. Re-aimed on every pass instead, forces
    // of mu_kin |F_N| ~ 1e5 kept turning in a jammed floc at (mu_stat, mu_kin) = (20, 20) and
    // moving the contacts Newton was converging, so that it gave up on them, they dropped to the
    // floor while they overlapped, and their pairs closed by several h_c a step (bench/README.md,
    // "Kinetic forces re-aimed after the rows settle").
    if (mu_kin > 0.0 && !released && passes.direction < kMaxDirectionPasses) {
      bool reaimed = false;
      for (int c : cluster_contacts) {
        if (contacts_[c].stuck) continue;
        kinetic_direction_[c] = kinetic_friction_direction(
            holding_force_[c], contact_slip_velocity(contacts_[c]), kinetic_direction_[c]);
        if (set_kinetic_force(c)) redirected = true;
        reaimed = true;
      }
      if (reaimed) ++passes.reaiming;
    }
    if (!released && !redirected) {
      if (passes.total() > 0) resolve_seconds_[thread] += seconds_since(first_pass_end);
      return true;
    }
    if (passes.total() == 0) first_pass_end = Clock::now();
    if (friction_released)
      ++passes.release;
    else if (released)
      ++passes.normal;
    else
      ++passes.direction;

    // Solve again from the free velocities with the new kinetic loads.
    for (int f : fibers)
      for (int i = s_.first_segment(f); i < s_.end_segment(f); ++i)
        loads_.friction_kinetic[i].setZero();
    for (int c : cluster_contacts)
      if (!contacts_[c].stuck) add_friction_load(contacts_[c], loads_.friction_kinetic);
    for (int f : fibers)
      for (int i = s_.first_segment(f); i < s_.end_segment(f); ++i) set_free_velocity(i);
  }
}

// Forward Euler on r and q (the rotation exp(dt w) applied exactly, then q normalised), then
// each fiber's centres are rebuilt from its new orientations along the joints (Eq. 5) about
// the Euler-updated centre of mass. Explicit steps open the joints at O(dt^2 |w|^2 l) per step,
// which in stuck clusters (|w| ~ 30 gammadot) the drift correction alone holds only at ~1e-4 l;
// the rebuild moves each centre by that O(dt^2) amount and closes every joint to round-off.
void Simulation::integrate_euler(double dt, double strain_after) {
  for (int i = 0; i < s_.segments(); ++i) {
    s_.r[i] += dt * V_[i].head<3>();
    const Vec3 w = V_[i].tail<3>();
    const double angle = w.norm() * dt;
    if (angle > 0.0) s_.q[i] = Quat(Eigen::AngleAxisd(angle, w.normalized())) * s_.q[i];
    s_.q[i].normalize();
  }
  for (int f = 0; f < s_.fibers(); ++f) close_joints(f);
  for (int i = 0; i < s_.segments(); ++i) {
    const double turn = V_[i].tail<3>().norm() * dt;
    if (!(turn <= diag_.max_rotation_per_step)) {  // NaN counts as the largest
      diag_.max_rotation_per_step = turn;
      diag_.max_rotation_segment = i;
    }
  }
  s_.strain = strain_after;  // not accumulated: frame strains stay exact
}

void Simulation::close_joints(int fiber) {
  const int first = s_.first_segment(fiber), n = s_.segments_of(fiber);
  if (n == 1) return;
  Vec3 com = Vec3::Zero(), x = Vec3::Zero(), x_sum = Vec3::Zero();
  for (int i = 0; i < n; ++i) com += s_.r[first + i];
  chain_.resize(n);
  for (int i = 0; i < n; ++i) {
    if (i > 0) x += P_.l * (axis(s_.q[first + i - 1]) + axis(s_.q[first + i]));
    chain_[i] = x;
    x_sum += x;
  }
  const Vec3 shift = (com - x_sum) / n;
  for (int i = 0; i < n; ++i) {
    const Vec3 closed = chain_[i] + shift;
    const double move = (closed - s_.r[first + i]).norm();
    if (!(move <= diag_.max_joint_correction)) {
      diag_.max_joint_correction = move;
      diag_.max_correction_segment = first + i;
    }
    s_.r[first + i] = closed;
  }
}

// Heun (explicit trapezoidal rule): V1 at x, V2 at x + dt V1, then x + dt (V1 + V2)/2.
// Each stage is a full constrained solve, so the joint rows hold at both.
void Simulation::integrate_heun(double dt, double strain_after) {
  stage_start_ = s_;
  V_stage_ = V_;
  integrate_euler(dt, strain_after);
  try {
    evaluate();
  } catch (const StepInterrupted&) {
    s_ = stage_start_;
    throw;
  }
  s_ = stage_start_;
  for (int i = 0; i < s_.segments(); ++i) V_[i] = 0.5 * (V_stage_[i] + V_[i]);
  integrate_euler(dt, strain_after);
}

void Simulation::wrap() { wrap_fibers(box(), s_); }

}  // namespace flocsim
