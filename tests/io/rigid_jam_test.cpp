// A jammed suspension of short rigid fibers (bench/data/rigid_jam_state.h5: N_seg 1, r_p 35,
// mu_stat 20, nL^3 52.4, 177 fibers in a 1.5 L box, at strain 15 of the short-fiber study). Its
// segments (70 b) are longer than half the box (52.5 b), so pairs touch at two periodic images
// at once. A search that took the minimum image only missed the second contact: fibers crossed
// into each other unseen until the minimum image flipped, then a contact 2 b deep turned a
// fiber by 0.9 rad in one step (step 322 from this state) and stopped the run.
#include <algorithm>
#include <string>

#include <gtest/gtest.h>

#include "dynamics/simulation.h"
#include "io/h5md.h"
#include "io/scene.h"

namespace flocsim {
namespace {

TEST(RigidJam, ShortRigidFibersInASmallBoxShearWithoutATurnBeyondTheRunsBound) {
  const std::string path = std::string(FLOCSIM_SOURCE_DIR) + "/bench/data/rigid_jam_state.h5";
  const auto reader = TrajectoryReader::open(path);
  const Params P = make_params(parse_scene(reader.scene_text(), path).model);
  ASSERT_EQ(P.N_seg, 1);
  ASSERT_GT(2.0 * P.l + 2.0 + P.h_c, 0.5 * P.box_side);  // the case of two images
  Simulation sim(P, reader.read_state(reader.frames() - 1), 1);
  double worst_turn = 0.0, deepest_first = 0.0, deepest_late = 0.0;
  for (int step = 1; step <= 500; ++step) {
    sim.step();
    ASSERT_EQ(sim.diagnostics().solver_failures, 0) << "step " << step;
    worst_turn = std::max(worst_turn, sim.diagnostics().max_rotation_per_step);
    for (const Contact& c : sim.contacts()) {
      if (step == 1) deepest_first = std::min(deepest_first, c.h);
      if (step > 300) deepest_late = std::min(deepest_late, c.h);
    }
  }
  // The state carries the overlaps of the missed contacts (h < 0: 1.2 b deep); the search now
  // sees them, and the repulsion pushes them out within the first 200 steps.
  EXPECT_LT(deepest_first, -1.0);
  EXPECT_GT(deepest_late, -0.05);
  // flocsim run stops a run at 0.5 rad in one step (run_command.cpp); a fiber turning with
  // the flow turns by ~gammadot dt = 1e-3 rad a step, and the fastest here by ~0.02.
  EXPECT_LT(worst_turn, 0.1);
}

}  // namespace
}  // namespace flocsim
