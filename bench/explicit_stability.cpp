// Largest stable gammadot dt of the Euler integrator for one free fiber in shear, by bisection,
// with explicit joint torques (the paper's scheme) and with the implicit bending rows. A step
// size counts as stable when a fiber sheared for 2 strain units never turns a segment by more
// than 0.5 rad in one step and ends with finite, bounded elastic energy (below 10x its largest
// value at the smallest step). Prints one line per S_eff; the search stops at dt = 0.1.
//
//   ./build/bench/explicit_stability [S_eff ...]      (default: 0.0005 0.05 1 4)
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "dynamics/elastic.h"
#include "dynamics/simulation.h"
#include "model/fiber_geometry.h"

namespace {

using namespace flocsim;

// One Fig. 3(a) fiber, bent by the shear from a tilted start, at stiffness S_eff and step dt.
Simulation free_fiber(double stiffness, double dt, Bending bending) {
  ModelSpec spec;
  spec.bending = bending;
  spec.fibers = 1;
  spec.box = 4.0;
  spec.mu_stat = 0.0;
  spec.stiffness = stiffness;
  spec.dt = dt;
  const Params P = make_params(spec);
  State s;
  s.segments_per_fiber = P.N_seg;
  append_equilibrium_fiber(P, Vec3::Constant(P.box_side / 2),
                           Quat(Eigen::AngleAxisd(1.0, Vec3(1, 1, 0).normalized())), s);
  return Simulation(P, s);
}

bool stable(double stiffness, double dt, double energy_bound, Bending bending) {
  Simulation sim = free_fiber(stiffness, dt, bending);
  for (long k = 0, steps = std::lround(2.0 / dt); k < steps; ++k) {
    sim.step();
    if (!(sim.diagnostics().max_rotation_per_step < 0.5)) return false;
  }
  const double U = bending_energy(sim.params(), sim.state());
  return std::isfinite(U) && U < energy_bound;
}

double max_energy(double stiffness, double dt) {
  Simulation sim = free_fiber(stiffness, dt, Bending::explicit_);
  double U = 0.0;
  for (long k = 0, steps = std::lround(2.0 / dt); k < steps; ++k) {
    sim.step();
    U = std::max(U, bending_energy(sim.params(), sim.state()));
  }
  return U;
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<double> stiffness;
  for (int i = 1; i < argc; ++i) stiffness.push_back(std::atof(argv[i]));
  if (stiffness.empty()) stiffness = {0.0005, 0.05, 1.0, 4.0};
  std::printf("N_seg 5, r_p 75, r_e 10.5, theta_eq 0.8, phi_eq 0.7, one fiber, Euler\n");
  std::printf("%10s %10s %16s %16s\n", "S_eff", "bending", "dt_max (stable)", "dt (unstable)");
  constexpr double kTop = 0.1;
  for (double S : stiffness) {
    const double bound = 10.0 * max_energy(S, 1e-6 / std::max(S, 1e-3)) + 1e-12;
    for (Bending bending : {Bending::explicit_, Bending::implicit}) {
      const char* name = bending == Bending::implicit ? "implicit" : "explicit";
      if (stable(S, kTop, bound, bending)) {
        std::printf("%10g %10s %16s %16s\n", S, name, ">= 0.1", "-");
        continue;
      }
      // Bracket: the twist mode's rate ~ 2 kappa_t / (8 pi l^3 XC) scales with S_eff.
      double lo = 1e-7, hi = kTop;
      while (!stable(S, lo, bound, bending)) lo /= 4.0;
      while (hi / lo > 1.05) {
        const double mid = std::sqrt(lo * hi);
        (stable(S, mid, bound, bending) ? lo : hi) = mid;
      }
      std::printf("%10g %10s %16.3g %16.3g\n", S, name, lo, hi);
    }
    std::fflush(stdout);
  }
  return 0;
}
