// Interrupting a step in progress (Simulation::set_interrupt_flag): a raised flag stops the
// step once its grace period has passed, with StepInterrupted, and leaves the state untouched.
#include <atomic>

#include <gtest/gtest.h>

#include "dynamics/initial_configuration.h"
#include "dynamics/simulation.h"

namespace flocsim {
namespace {

Params small_suspension() {
  ModelSpec spec;
  spec.fibers = 12;
  spec.box = 1.0;
  spec.dt = 1e-3;
  return make_params(spec);
}

TEST(Interrupt, RaisedFlagStopsTheStepAndKeepsTheState) {
  const Params P = small_suspension();
  Simulation sim(P, random_suspension(P, 5));
  for (int k = 0; k < 5; ++k) sim.step();
  const State before = sim.state();
  std::atomic<int> flag{15};
  sim.set_interrupt_flag(&flag, 0.0);
  EXPECT_THROW(sim.step(), StepInterrupted);
  EXPECT_EQ(sim.state().step, before.step);
  for (int i = 0; i < before.segments(); ++i) {
    EXPECT_EQ(sim.state().r[i], before.r[i]) << "segment " << i;
    EXPECT_EQ(sim.state().q[i].coeffs(), before.q[i].coeffs()) << "segment " << i;
  }
}

TEST(Interrupt, WithinTheGracePeriodTheStepFinishes) {
  const Params P = small_suspension();
  Simulation sim(P, random_suspension(P, 5));
  std::atomic<int> flag{15};
  sim.set_interrupt_flag(&flag, 3600.0);  // the run loop stops at its epoch boundary first
  EXPECT_NO_THROW(sim.step());
  EXPECT_EQ(sim.state().step, 1);
}

}  // namespace
}  // namespace flocsim
