// Initial configurations from outside a run: a frame of an H5MD trajectory, or a configuration
// text file; and resolve_initial_configuration(), which builds a run's first frame from the
// scene's [initial] table (random, star or file).
//
// Configuration text: any file that is not HDF5, in the format of kConfigurationTextFormat
// below (the one description of it; `flocsim run --help` prints it).
//
// A configuration fixes N_fib and, for a file, the box side. Against the scene: fiber.segments
// must equal the file's segments per fiber, the joints must close with the scene's l = r_p /
// N_seg, pin joints must hold; an H5MD file's own fiber.aspect_ratio and fiber.joint must equal
// the scene's. suspension.fibers, suspension.box and suspension.concentration, where the scene
// sets them, must agree with the configuration; unset, they are taken from it. Every problem is
// a ConfigurationError whose message names the file, what is wrong and what is allowed.
//
// An H5MD frame at a strain that is not a whole number has a Lees–Edwards offset, which a new
// run (starting at strain 0, offset 0) does not have: its fibers near the z faces would meet
// other images. Such a frame is refused; frames at whole strains (every frame of a run with
// run.frame_every = 1) are taken as they are.
#pragma once

#include <iosfwd>
#include <string>
#include <string_view>

#include "dynamics/initial_configuration.h"
#include "io/scene.h"
#include "model/state.h"

namespace flocsim {

inline constexpr std::string_view kConfigurationTextFormat =
    R"(Configuration text (initial.file that is not HDF5; lengths in fiber radii b):

  # flocsim configuration          '#' starts a comment; blank lines are ignored
  box 336                          the box side [b], once, before the first segment
  0  160.1 168 151.3  1 0 0 0      one line per segment: fiber x y z, then its orientation,
  0  160.1 168 167.3  1 0 0 0      either a unit quaternion w x y z (body -> lab, the segment
  1  ...                           axis p = R e3) or the unit axis px py pz

Fibers are numbered 0, 1, ... in order; a fiber's segments are consecutive lines in chain order
(segment i's end r_i + l p_i is segment i+1's start r_(i+1) - l p_(i+1), l = r_p / N_seg), and
every fiber has fiber.segments segments. With axes only, the body frames are carried along the
fiber from the least rotation of e3 onto its first axis (no twist): right for straight or
planar shapes with ball joints; give quaternions where the frame matters (phi_eq != 0, pin
joints). Orientations within 1e-3 of unit length are normalised, others refused. Each fiber's
centre of mass must lie in [0, side)^3, and no two segments may overlap by more than 0.5 b.
)";

struct ConfigurationFile {
  State state;            // strain 0, step 0
  double box_side = 0.0;  // [b]
  std::string source;     // for messages: "run.h5 frame 4 (strain 4)" or "floc.txt"
  // From an H5MD file's /parameters; empty for a text file.
  std::string aspect_ratio, joint;
};

// Reads a configuration: an HDF5 file (by its signature) as an H5MD trajectory of flocsim, taking
// frame `frame` (negative: from the end), any other file as configuration text. Checks the
// file's own shape (whole fibers of equal length, unit orientations, the box); the checks
// against a scene are resolve_initial_configuration()'s. Throws ConfigurationError.
ConfigurationFile read_configuration_file(const std::string& path, int frame = -1);

// Writes `s` in the text format above (quaternions, shortest round-trip digits).
void write_configuration_text(std::ostream& out, const State& s, double box_side);

// The first frame of a run of `scene`: random_suspension() (configuration "random"), the star
// floc ("star") or the file's configuration ("file"). For "star" and "file", sets
// scene.model.fibers, .box and .concentration to the configuration's (ConfigurationError where
// the scene sets one of them otherwise), so that make_params(scene.model) is the run's and
// format_scene(scene) records it. The configuration passes check_configuration(). Throws
// ConfigurationError (prefixed with the file, or "initial.configuration = \"star\""), or the
// std::runtime_error of random_suspension().
State resolve_initial_configuration(Scene& scene);

// For a resumed run of a "star" or "file" scene: the N_fib and box side [b] it started with
// (from the trajectory's stored scene), applied to `scene` as resolve_initial_configuration()
// did, without reading the file again. Throws ConfigurationError where the scene sets them
// otherwise.
void apply_configuration_size(Scene& scene, int fibers, double box_side, const std::string& source);

}  // namespace flocsim
