// Time-step convergence of the Fig. 3(a) system (68 fibers, zeta 1.5), where it is hardest: in
// the floc. The suspension is sheared from its random placement to strain `start` (default 20,
// one floc holding most fibers), then integrated over a further strain `span` (default 0.2,
// short enough that the trajectories do not separate chaotically) with each gammadot dt, from
// the same state. Prints, against the smallest step, the RMS and largest segment displacement
// error [b] and the RMS orientation error [rad], with the explicit torques where they are stable.
// Forward Euler is first order: the errors should halve with dt.
//
//   ./build/bench/dt_convergence [start] [span]
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "dynamics/initial_configuration.h"
#include "dynamics/simulation.h"

namespace {

using namespace flocsim;

Params fig3a(double dt, Bending bending) {
  ModelSpec s;  // the defaults are the Fig. 3(a) fiber and friction
  s.concentration = 20.0;
  s.box = 1.5;
  s.dt = dt;
  s.bending = bending;
  return make_params(s);
}

State advance(const State& start, double dt, Bending bending, double span, double* min_gap) {
  const Params P = fig3a(dt, bending);
  State s = start;
  s.step = 0;
  s.strain = 0.0;
  Simulation sim(P, s, 1);
  const long steps = std::lround(span / dt);
  *min_gap = 1e300;
  for (long k = 0; k < steps; ++k) {
    sim.step();
    for (const Contact& c : sim.contacts()) *min_gap = std::min(*min_gap, c.h);
  }
  return sim.state();
}

}  // namespace

int main(int argc, char** argv) {
  const double start_strain = argc > 1 ? std::atof(argv[1]) : 20.0;
  const double span = argc > 2 ? std::atof(argv[2]) : 0.2;

  const Params P0 = fig3a(1e-3, Bending::implicit);
  Simulation warmup(P0, random_suspension(P0, 1), 1);
  while (warmup.state().strain < start_strain) warmup.step();
  const State start = warmup.state();
  warmup.step();
  std::printf("Fig. 3(a), %d fibers, sheared to strain %g (largest cluster %d fibers, %d "
              "contacts), then strain %g more\n",
              P0.N_fib, start_strain, warmup.diagnostics().largest_cluster,
              warmup.diagnostics().contacts, span);

  const double dt_ref = 2.5e-5;
  double gap = 0.0;
  const State reference = advance(start, dt_ref, Bending::implicit, span, &gap);
  std::printf("reference: implicit, gammadot dt = %g (min gap h %.3f b)\n", dt_ref, gap);
  std::printf("%9s %9s %14s %14s %16s %10s\n", "bending", "dt", "rms dr [b]", "max dr [b]",
              "rms dangle [rad]", "min h [b]");
  for (Bending bending : {Bending::implicit, Bending::explicit_}) {
    for (double dt : {5e-5, 1e-4, 2e-4, 5e-4, 1e-3, 2e-3}) {
      if (bending == Bending::explicit_ && dt > 5e-4) continue;  // unstable (bench/README.md)
      const State s = advance(start, dt, bending, span, &gap);
      double sum_r = 0.0, max_r = 0.0, sum_a = 0.0;
      for (int i = 0; i < s.segments(); ++i) {
        // Whole fibers are wrapped by their centre of mass: compare through the box image.
        Vec3 d = s.r[i] - reference.r[i];
        for (int k = 0; k < 3; ++k) d[k] -= P0.box_side * std::round(d[k] / P0.box_side);
        sum_r += d.squaredNorm();
        max_r = std::max(max_r, d.norm());
        const double a = s.q[i].angularDistance(reference.q[i]);
        sum_a += a * a;
      }
      const double n = s.segments();
      std::printf("%9s %9g %14.3e %14.3e %16.3e %10.3f\n",
                  bending == Bending::implicit ? "implicit" : "explicit", dt,
                  std::sqrt(sum_r / n), max_r, std::sqrt(sum_a / n), gap);
      std::fflush(stdout);
    }
  }
  return 0;
}
