// Model parameters: the paper's dimensionless groups (DESIGN §3) and every derived quantity.
//
// Internal units: fiber radius b = 1, time 1/gammadot = 1 (time == strain), eta0 = 1.
// Lengths in b, forces in eta0 gammadot b^2, torques in eta0 gammadot b^3.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace flocsim {

enum class JointType { ball, pin };
enum class Integrator { euler, heun };
// How the joint torques enter a step: explicitly (the paper), or linearly implicitly as compliant
// rows of the solver, which removes the time-step limit that stiffness sets (DESIGN §4.7).
enum class Bending { implicit, explicit_ };
// A contact released by mu_stat whose mu_kin |F_N| exceeds the force that held it (possible
// only for mu_kin > mu_stat; dynamics/friction.h): eq7 applies mu_kin |F_N| as Eq. 7 reads, so
// the slip reverses within the step; no_reversal keeps it stuck, so contacts slide only above
// max(mu_stat, mu_kin) |F_N| (the Filippov solution of the discontinuous law: at zero slip the
// force may be anything up to max(mu_stat, mu_kin) |F_N|).
enum class KineticLaw { eq7, no_reversal };

// What a user chooses. Defaults are the paper's Fig. 3(a) values where it gives them.
struct ModelSpec {
  // [fiber]
  int segments = 5;              // N_seg; 1 = rigid fiber
  double aspect_ratio = 75.0;    // r_p = L/d
  double stiffness = 0.05;       // S_eff = E_Y I/(eta0 gammadot L^4); easy axis when anisotropic
  double stiffness_hard = 0.0;   // (S_eff)_hard; 0 = isotropic (same as stiffness)
  double twist_ratio = 0.67;     // kappa_t / (kappa_b)_easy
  double theta_eq = 0.8;         // equilibrium bend angle at every joint (rad)
  double phi_eq = 0.7;           // equilibrium twist angle at every joint (rad)
  JointType joint = JointType::ball;
  double equivalent_aspect_ratio = 0.0;  // r_e override; 0 = 0.7 r_p / N_seg (paper)

  // [classes]: a polydisperse suspension as classes of fibers, each a fraction of N_fib. Empty
  // fraction: every fiber as [fiber]. The other lists are empty (the [fiber] value for every
  // class) or give one value per class. Segments keep [fiber]'s half-length l = r_p / N_seg, so
  // a class's length is 2 l N_seg; a class without a stiffness has [fiber]'s E_Y I (the same
  // material), its S_eff = E_Y I / (eta0 gammadot L_class^4).
  std::vector<double> class_fraction;
  std::vector<int> class_segments;      // N_seg of each class
  std::vector<double> class_stiffness;  // S_eff of each class, by its own length
  std::vector<double> class_theta_eq;   // [rad]
  std::vector<double> class_phi_eq;     // [rad]

  // [suspension]
  double concentration = 20.0;   // nL^3
  double box = 1.5;              // zeta = box side / L
  int fibers = 0;                // N_fib; 0 = round(nL^3 zeta^3)

  // [contact]
  double mu_stat = 20.0;
  double mu_kin = 0.0;
  KineticLaw kinetic_law = KineticLaw::eq7;  // when mu_kin |F_N| exceeds the holding force
  double repulsion = 150.0;        // F/(6 pi eta0 l b gammadot)
  double decay = 20.0;             // a b
  double range = 0.33;             // h_c / b
  double attraction = 0.0;         // A_N
  double attraction_decay = 35.0;  // a_A b^2

  // [run]
  double dt = 2e-4;               // gammadot dt
  double strain = 10.0;           // total strain gamma
  Integrator integrator = Integrator::euler;
  Bending bending = Bending::implicit;
  double drift_beta = 0.2;        // fraction of a constraint violation removed per step
  // Largest closing of a contact gap in one step, as a fraction of h_c: a step that would close
  // a pair by more is taken in substeps (Simulation::step). 0: never.
  double max_approach = 0.5;
  double shear_rate = 1.0;        // ambient shear rate / gammadot: 1 = simple shear, 0 = quiescent
  std::uint64_t seed = 1;
};

// Most steps one run may take. The step counter is an int64 and strain = step * dt is formed in
// double, exact to 2^53 = 9e15; the bound is set far lower by what a run can finish: at the
// engine's fastest (two rigid fibers, 3e4 steps/s measured) 1e12 steps take a year, so a larger
// count is a run.strain or run.dt off by orders of magnitude. Frame and checkpoint intervals
// are counted in the same steps.
inline constexpr double kMaxRunSteps = 1e12;

// Smallest time step [strain]. The smallest any force law of the model needs is ~7e-6
// (explicit bending at S_eff = 4, bench/README.md); 1e-8 leaves a factor 700 below it and keeps
// the terms that scale as 1/dt (drift correction beta g/dt, implicit compliance 1/(k dt))
// finite: at 1e-300 they overflow and the first step is NaN.
inline constexpr double kMinTimeStep = 1e-8;

// Most segments in one box. The random placement compares every pair of fibers, and a frame of
// 1e7 segments is 0.6 GB of positions and orientations: beyond it a run cannot finish.
inline constexpr double kMaxSegments = 1e7;

// Validation error: names the key, the offending value and what is allowed.
class ParamError : public std::runtime_error {
 public:
  ParamError(std::string key, std::string value, std::string allowed)
      : std::runtime_error(key + " = " + value + ": " + allowed),
        key_(std::move(key)), value_(std::move(value)), allowed_(std::move(allowed)) {}
  const std::string& key() const { return key_; }
  const std::string& value() const { return value_; }
  const std::string& allowed() const { return allowed_; }

 private:
  std::string key_, value_, allowed_;
};

// Resistance functions of an isolated prolate spheroid (Kim & Karrila 1991, ch. 3).
struct ResistanceFunctions {
  double XA, YA, XC, YC, YH;
};
ResistanceFunctions spheroid_resistance(double r_e);

// One class of fibers of a suspension: a monodisperse one has a single class, [fiber] itself.
// Fibers first_fiber .. first_fiber + count - 1 belong to it (classes in order of [classes]).
struct FiberClass {
  double fraction;     // requested share of N_fib
  int count;           // fibers of the class: round(fraction N_fib), largest remainders
  int first_fiber;
  int N_seg;           // segments per fiber
  double L;            // fiber length 2 l N_seg [b]
  double stiffness;    // S_eff = EI / (eta0 gammadot L^4)
  double EI;           // bending stiffness (easy axis) [eta0 gammadot b^4]
  double kappa_b;      // (kappa_b)_easy = EI/(2l) [eta0 gammadot b^3]
  double kappa_hard;   // (kappa_b)_hard; == kappa_b when isotropic
  double kappa_t;      // twist_ratio * kappa_b
  double theta_eq;     // [rad]
  double phi_eq;       // [rad]
};

// Validated, read-only parameters with all derived quantities. Build with make_params().
struct Params {
  ModelSpec spec;

  int N_seg;           // segments per fiber ([fiber].segments; per class: classes[k].N_seg)
  int N_fib;           // fibers in the box
  double l;            // segment half-length [b]
  double L;            // fiber length 2 l N_seg [b]; polydisperse: the number-mean length
  double EI;           // bending stiffness (easy axis) [eta0 gammadot b^4]
  double kappa_b;      // (kappa_b)_easy = EI/(2l) [eta0 gammadot b^3]
  double kappa_hard;   // (kappa_b)_hard; == kappa_b when isotropic; unused for pin joints
  double kappa_t;      // twist_ratio * kappa_b
  double r_e;          // equivalent spheroid aspect ratio
  double box_side;     // zeta L [b]
  double number_density;       // n = N_fib / V [b^-3]
  double F_rep;        // repulsion magnitude F = 6 pi l * repulsion [eta0 gammadot b^2]
  double h_c;          // contact range [b]
  ResistanceFunctions res;
  std::vector<FiberClass> classes;  // one per class of [classes]; [fiber] alone if none
  std::vector<int> fiber_class;     // class of each fiber (N_fib)

  bool polydisperse() const { return classes.size() > 1; }
  const FiberClass& fiber(int f) const { return classes[fiber_class[f]]; }
  // Segment counts of the fibers, in order: the layout a state of this suspension has.
  std::vector<int> fiber_lengths() const;
  int total_segments() const;
  double longest_fiber() const;  // the largest class length [b]

  bool anisotropic() const { return spec.joint == JointType::pin || kappa_hard != kappa_b; }
};

// Validates `spec` (throws ParamError) and computes every derived quantity.
Params make_params(const ModelSpec& spec);

// "160 fibers x 5 segments", or for classes "160 fibers (80 x 3 and 80 x 7 segments)".
std::string describe_fibers(const Params& P);

// Radius of curvature of a U fiber, Eq. 9: R_U = (l/sin(theta/2) + l/tan(theta/2))/2 [b].
double u_fiber_radius(double l, double theta_eq);

// The dimensionless curvature of Fig. 7, b/R_U = 1/R_U with lengths in b. Eq. 9 is
// R_U = (l/2) cot(theta_eq/4), so b/R_U = (2/l) tan(|theta_eq|/4): 0 for a straight fiber.
double u_fiber_curvature(double l, double theta_eq);

// theta_eq that gives the curvature b/R_U by Eq. 9: 4 atan(l b/R_U / 2) [rad]. Throws
// ParamError unless 0 <= b/R_U <= 2/l (theta_eq up to pi).
double theta_eq_for_curvature(double l, double b_over_R_U);

// The crowding factor of papermakers (Kerekes and Schell), N = (2/3) C_v r_p^2, C_v the fibers'
// volume fraction as straight cylinders of length L and diameter L/r_p: N = (pi/6) nL^3.
double crowding_factor(double nL3);

}  // namespace flocsim
