// Shared by the analysis tests: a hand-built state written as a trajectory and analysed.
#pragma once

#include <string>

#include "analysis/trajectory_analysis.h"
#include "io/h5md.h"

namespace flocsim::test {

// `s` written as `frames` identical frames at strains 0, 1, ... (a frozen state) to
// FLOCSIM_BINARY_DIR/<name>.h5 under `scene_text`, analysed from strain 0.
inline TrajectoryAnalysis analyse_frozen(const std::string& name, const Params& P,
                                         const std::string& scene_text, State s, int frames) {
  const std::string path = std::string(FLOCSIM_BINARY_DIR) + "/" + name + ".h5";
  {
    TrajectoryWriter w = TrajectoryWriter::create(path, P, scene_text);
    for (int frame = 0; frame < frames; ++frame) {
      s.step = frame;
      s.strain = frame;
      w.append_frame(s, LeesEdwardsBox::at_strain(P.box_side, s.strain), FrameObservables{});
    }
    w.write_checkpoint(s);
  }
  return analyze_trajectory(TrajectoryReader::open(path), AnalysisOptions{0.0, 0.02, 3.0});
}

}  // namespace flocsim::test
