// One time step as a list of named stages (DESIGN §4.7):
//   find_contacts -> add_contact_forces -> add_bending -> solve_constraints (joints + stuck
//   friction, Coulomb active set) -> integrate -> wrap.
// Loads are kept by term so that tests and the trajectory can look at each.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <map>
#include <memory>
#include <stdexcept>
#include <vector>

#include "dynamics/box.h"
#include "dynamics/constraints.h"
#include "dynamics/contacts.h"
#include "dynamics/hydrodynamics.h"
#include "dynamics/solver.h"
#include "dynamics/worker_pool.h"
#include "model/params.h"
#include "model/state.h"

namespace flocsim {

// Generalised loads (force, torque) on every segment, by term [eta0 gammadot b^2, ... b^3].
struct SegmentLoads {
  std::vector<Vec6> elastic;           // bending and twisting (Eq. 3), with the implicit increment
  std::vector<Vec6> contact;           // normal repulsion / attraction
  std::vector<Vec6> friction_kinetic;  // sliding contacts (Eq. 7)
  std::vector<Vec6> joint;             // J^T lambda of joint and pin rows (X_i, hinge torques)
  std::vector<Vec6> friction_static;   // J^T lambda of stuck-contact rows (Eq. 6)
  void reset(int segments);
};

struct StepDiagnostics {
  int contacts = 0;             // segment pairs with h < h_c
  int stuck = 0;                // contacts held by static friction at the end of the step
  int sliding = 0;              // contacts over the static limit
  int normal_floor_binds = 0;   // contacts whose implicit normal force the floor held (below)
  // Contacts whose repulsion was linearised again about the gap the solve predicted at the end
  // of the step, because its linearisation about the start gap ended the step tensile.
  int normal_relinearized = 0;
  // Sliding contacts whose kinetic force mu_kin |F_N| exceeds the force that held them stuck:
  // no self-consistent sliding exists there and the slip reverses within the step (friction.h).
  int kinetic_over_holding = 0;
  int coulomb_iterations = 0;   // re-solves of the active set, summed over clusters; of them
  int coulomb_release_passes = 0;    // ... after the Coulomb law released a stuck contact,
  int coulomb_normal_passes = 0;     // ... after only normal rows changed (floor, Newton pass),
  int coulomb_direction_passes = 0;  // ... that only re-aimed sliding contacts' kinetic force
  // Most evaluations of one cluster's solve that re-aimed sliding contacts' kinetic force: only
  // those that changed no row do (at most kMaxDirectionPasses, friction.h).
  int kinetic_reaiming_passes = 0;
  int clusters = 0;             // clusters with stuck contacts (>= 2 fibers or self-contact)
  int largest_cluster = 0;      // fibers in the largest such cluster
  int solver_failures = 0;      // singular cluster systems (should stay 0)
  int factorizations = 0;       // sparse LDL^T numeric factorisations; of them, made because
  int factorizations_new_pattern = 0;  // ... the rows' pattern had no factor yet,
  int factorizations_new_epoch = 0;    // ... a factorisation epoch began,
  int factorizations_stale = 0;        // ... the kept factor no longer served (ClusterFactorization)
  int cg_iterations = 0;        // conjugate-gradient iterations between them
  double max_rotation_per_step = 0.0;  // largest |w| dt of the step [rad]
  int max_rotation_segment = -1;       // ... on this segment
  // Largest closing of a contact's gap over the step, -dt n.du [b] (0 if none closes): the step
  // is detection-safe while it stays well below the contact range h_c.
  double max_approach_per_step = 0.0;
  int substeps = 1;  // the step was taken as this many (sub)steps (run.max_approach)
  // The step was taken again from its start, in 4 then 16 substeps, this many times because it
  // opened a joint beyond Simulation::kRetryJointOpening (0 for nearly every step).
  int retries = 0;
  double max_joint_correction = 0.0;   // largest move that closed the joints after the step [b]
  int max_correction_segment = -1;     // ... of this segment
};

// Wall time spent in each stage since construction or reset_stage_times() [s].
struct StageTimes {
  double find_contacts = 0.0;  // cell list, closest points
  double loads = 0.0;          // contact forces, bending and twisting
  double solve = 0.0;          // mobilities, rows, clusters, Coulomb active set
  double integrate = 0.0;      // positions, orientations, joint closing, wrapping
  // Parts of `solve`, summed over threads [thread-s]:
  SparseSolveTimes sparse;        // the sparse cluster solves, by part
  double coulomb_resolves = 0.0;  // every solve of a cluster after its first pass of the step
};

class NeighborSearch;

// Thrown by Simulation::step() or evaluate() when the interrupt flag is raised during a step;
// the state is left as it was before the step.
struct StepInterrupted : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class Simulation {
 public:
  Simulation(const Params& P, State initial, int threads = 1);
  ~Simulation();
  // The contact finder refers to params(): a Simulation stays where it was built.
  Simulation(const Simulation&) = delete;
  Simulation& operator=(const Simulation&) = delete;

  void step();

  const Params& params() const { return P_; }
  const State& state() const { return s_; }
  State& mutable_state() { return s_; }
  LeesEdwardsBox box() const {
    return LeesEdwardsBox::at_strain(P_.box_side, s_.strain, P_.spec.shear_rate);
  }
  const std::vector<Vec6>& velocities() const { return V_; }
  const std::vector<double>& multipliers() const { return lambda_; }
  const std::vector<ConstraintRow>& rows() const { return rows_; }
  const std::vector<Contact>& contacts() const { return contacts_; }
  const SegmentLoads& loads() const { return loads_; }
  const StepDiagnostics& diagnostics() const { return diag_; }
  // Rebuilds of the contact search's candidate list since construction (dynamics/pair_list.h).
  long candidate_list_rebuilds() const;
  StageTimes stage_times() const;
  void reset_stage_times();

  // A step in progress stops at its next cluster solve, or Coulomb pass of one, once *flag has
  // been nonzero for `grace` seconds (a signal handler sets it; the run loop meanwhile stops at
  // its next epoch boundary as usual), and throws StepInterrupted: a step that takes minutes
  // (a pathological cluster) does not hold up a SIGTERM. nullptr: never interrupted.
  void set_interrupt_flag(const std::atomic<int>* flag, double grace) {
    interrupt_ = flag;
    interrupt_grace_ = grace;
  }

  // Velocities of every segment for the current state, without advancing (fills the
  // accessors above). step() calls it.
  void evaluate();

  // Drops the clusters' kept factorisations (ClusterFactorization), so that the next solves
  // start as those of a Simulation built from this state do. A run calls it at every checkpoint:
  // a run resumed from one then takes exactly the steps the uninterrupted run takes. step()
  // drops their numeric part itself every ClusterFactorization::kEpochSteps steps.
  void forget_factorizations() { factorization_of_cluster_.clear(); }
  // Off: every sparse cluster solve refactorises instead of iterating on a kept factor (for
  // measuring; results then differ at the iteration's tolerance, RowSystemSolver).
  void set_iterative_cluster_solves(bool on) {
    for (auto& solver : solvers_) solver->set_iterative(on);
  }

 private:
  void find_contacts();
  void add_contact_forces();
  void add_bending();
  void solve_constraints();
  // Advance the state by dt to the box of strain_after (the step counter is step()'s).
  void integrate(double dt, double strain_after);
  void advance(double dt, double strain_before, double strain_after, int depth);
  void integrate_euler(double dt, double strain_after);
  void integrate_heun(double dt, double strain_after);
  void close_joints(int fiber);
  void take_in_substeps(int n, double dt, double strain_before, double strain_after, int depth);
  // How this evaluation's contacts closed over the (sub)step of dt just integrated, by the exact
  // segment distance at the same image [b]: the largest decrease of a gap, and the largest part
  // of a decrease that the solved velocities at the contact point did not predict.
  struct GapClosure {
    double closed = 0.0, unpredicted = 0.0;
  };
  GapClosure gap_closure(double dt) const;
  // A (sub)step whose gaps closed by more than this [h_c] beyond what the velocities at the
  // contact points predicted is taken again in substeps (advance).
  static constexpr double kUnpredictedClosure = 0.1;
  void wrap();

  // Re-solves of one cluster's active set, by what called for each (StepDiagnostics).
  struct CoulombPasses {
    int release = 0, normal = 0, direction = 0;
    int reaiming = 0;  // evaluations that re-aimed kinetic forces (none that changed a row)
    int total() const { return release + normal + direction; }
  };
  bool solve_cluster(const std::vector<int>& fibers, int thread, ClusterFactorization* cache,
                     CoulombPasses& passes);
  bool couples(int contact) const;
  void set_free_velocity(int seg);
  // Velocity of b's contact point relative to a's, with b's image velocity in `box` [b gammadot].
  Vec3 contact_relative_velocity(const Contact& c, const LeesEdwardsBox& box) const;
  Vec3 contact_slip_velocity(const Contact& c) const;  // its tangential part

  Params P_;
  State s_;
  int threads_;
  double step_dt_;  // gammadot dt of the (sub)step being solved: run.dt, or a substep of it
  int joint_rows_ = 0;  // rows_[0, joint_rows_) are joints; the rest stuck-contact pairs
  std::vector<ConstraintRow> rows_;
  std::vector<double> lambda_;
  std::vector<SegmentMobility> M_;
  std::vector<Vec6> V_inf_, V_;
  std::vector<Vec3> chain_;     // close_joints scratch
  std::vector<Vec3> bending_torque_;  // add_bending scratch
  State stage_start_;           // Heun: state at the start of the step
  State step_start_;            // state at the start of the step: for a retry, or an interrupt
                                // while it is taken in substeps
  bool split_ = false;          // this step is being taken in substeps
  static constexpr int kMaxSubsteps = 16;      // substeps a (sub)step is split into, at most
  static constexpr int kMaxSubstepDepth = 2;   // levels of splitting: at most 256 per step
  // State at the start of a substep at splitting depth 1 .. kMaxSubstepDepth - 1 (depth 0 is
  // the step, step_start_), kept while it is integrated so that a (sub)step whose gaps closed
  // too far can be taken again in substeps (advance).
  std::array<State, kMaxSubstepDepth - 1> substep_start_;
  int taken_substeps_ = 0;                     // (sub)steps integrated in this step
  double worst_taken_approach_ = 0.0;          // their largest approach [b]
  // Over the (sub)steps of the step: the largest move that closed the joints [b] and turn [rad].
  double worst_joint_correction_ = 0.0, worst_rotation_ = 0.0;
  int worst_correction_segment_ = -1, worst_rotation_segment_ = -1;

 public:
  // A step whose (sub)steps opened some joint by more than this [l] is taken again from its
  // start as 4, then 16, equal substeps. Stable steps open joints by < 1e-4 l (run_command's
  // bound for stopping a run is 1e-2 l); a fast rotation of a segment across its axis opens
  // them by ~ l (|w| dt)^2 / 2, which a larger step meets first.
  static constexpr double kRetryJointOpening = 1e-3;

 private:
  std::vector<Vec6> V_stage_;   // Heun: velocities of the first stage
  std::vector<Contact> contacts_;
  std::vector<std::vector<int>> contacts_of_fiber_;
  std::vector<int> contact_row_;  // first of the two rows of each stuck contact, or -1
  // Of a contact released this step (friction.h): its static force at release (on a; the
  // holding force and the direction of impending slip), the unit direction of its kinetic force,
  // and the normal force that sets its magnitude (of the releasing solve; the floor once it binds).
  std::vector<Vec3> holding_force_;
  std::vector<Vec3> kinetic_direction_;
  std::vector<double> release_F_N_;
  std::vector<int> normal_row_;      // implicit normal-force row of each contact, or -1
  std::vector<double> explicit_F_N_; // F_N(h) at the start of the step
  std::vector<char> normal_released_; // the floor replaced the contact's implicit normal row
  std::vector<char> relinearized_;     // passes that linearised its normal law about the end gap
  std::vector<double> linearized_at_;  // ... the gap h* of the last of them [b]
  // Least end-of-step normal force [eta0 gammadot b^2]: min(0, least F_N(h) over 0 <= h <= h_c).
  // The linearised F_N(h) - k dt dh/dt goes below it when a load pulls a pair apart faster than
  // 1/(a dt); the law itself never does. 0 without attraction: a purely repulsive contact can
  // push, never pull (nor carry friction while it pulls).
  double normal_floor_ = 0.0;
  SegmentLoads loads_;
  StepDiagnostics diag_;
  StageTimes times_;
  std::unique_ptr<WorkerPool> pool_;
  std::vector<std::unique_ptr<RowSystemSolver>> solvers_;  // one per thread
  std::vector<double> resolve_seconds_;                    // per thread: StageTimes

  std::map<int, ClusterFactorization> factorization_of_cluster_;  // by the cluster's first fiber
  bool interrupt_requested() const;
  const std::atomic<int>* interrupt_ = nullptr;
  double interrupt_grace_ = 0.0;                           // [s]
  mutable std::atomic<std::int64_t> interrupt_seen_ns_{-1};  // when the flag was first seen
  long evaluations_ = 0;
  std::unique_ptr<NeighborSearch> finder_;
};

}  // namespace flocsim
