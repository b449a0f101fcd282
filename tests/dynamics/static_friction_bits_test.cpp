// Static friction alone (mu_kin = 0, as in every scene of the paper's Figs. 3-7) must keep the
// trajectories it had before the kinetic law of Eq. 7 was changed: a hash of the state's bits
// after a short run of Fig. 3(a)-like suspensions is pinned in
// tests/data/regression/static_friction_bits.expected (see that file for the commit that wrote
// it). A change of one bit anywhere in a step of these runs changes the hash; round-off does not
// stay small in a dense suspension, so there is no tolerance to give.
//
// After an intended change of the static-friction physics, regenerate the file with
//     FLOCSIM_WRITE_EXPECTED=1 FLOCSIM_COMMIT=$(git rev-parse --short HEAD) ./build/tests/static_friction_bits_test
// and say in the commit why the bits moved.
#include <bit>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "dynamics/initial_configuration.h"
#include "dynamics/simulation.h"

namespace flocsim {
namespace {

const std::filesystem::path kExpected =
    std::filesystem::path(FLOCSIM_TEST_DATA_DIR) / "regression" / "static_friction_bits.expected";

// FNV-1a over the bits of every position, orientation and the strain.
std::uint64_t state_hash(const State& s) {
  std::uint64_t h = 1469598103934665603ull;
  auto add = [&](double x) {
    const auto bits = std::bit_cast<std::uint64_t>(x);
    for (int k = 0; k < 8; ++k) {
      h ^= (bits >> (8 * k)) & 0xffu;
      h *= 1099511628211ull;
    }
  };
  for (const Vec3& r : s.r) add(r.x()), add(r.y()), add(r.z());
  for (const Quat& q : s.q) add(q.w()), add(q.x()), add(q.y()), add(q.z());
  add(s.strain);
  return h;
}

struct Case {
  std::string name;
  double mu_stat;
};

// The paper's Fig. 3(a) fibers (N_seg 5, r_p 75, S_eff 0.05, theta_eq 0.8, phi_eq 0.7) at
// nL^3 = 20 in a 1.5 L box (68 fibers), at the scenes' step gammadot dt = 1e-3, to strain 1.5
// (~35 contacts by then).
// mu_stat = 20 is Fig. 3(a); at mu_stat = 1 many contacts reach the static limit and are
// released every step, the path that the kinetic law shares with static friction.
struct Outcome {
  std::uint64_t hash = 0;
  long released = 0;  // contact-steps that ended sliding
  int contacts = 0;   // at the last step
};

constexpr int kSteps = 1500;

Outcome run(const Case& c, int threads) {
  ModelSpec spec;
  spec.mu_stat = c.mu_stat;
  spec.mu_kin = 0.0;
  spec.dt = 1e-3;
  const Params P = make_params(spec);
  Simulation sim(P, random_suspension(P, 11), threads);
  Outcome out;
  for (int k = 0; k < kSteps; ++k) {
    sim.step();
    out.released += sim.diagnostics().sliding;
  }
  out.hash = state_hash(sim.state());
  out.contacts = sim.diagnostics().contacts;
  return out;
}

const std::vector<Case> kCases = {{"fig3a_mu_stat_20", 20.0}, {"mu_stat_1", 1.0}};

std::map<std::string, std::string> read_expected() {
  std::ifstream in(kExpected);
  std::map<std::string, std::string> hash_of;
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    std::string name, hash;
    fields >> name >> hash;
    hash_of[name] = hash;
  }
  return hash_of;
}

TEST(StaticFrictionBits, MuKinZeroKeepsTheTrajectoriesBitForBit) {
  if (std::getenv("FLOCSIM_WRITE_EXPECTED")) {
    std::ofstream out(kExpected);
    out << "# State hashes (FNV-1a of every position, orientation and the strain) after 1500 steps\n"
           "# of gammadot dt = 1e-3 of random_suspension(seed 11) with the Fig. 3(a) fibers,\n"
           "# mu_kin = 0; written by tests/dynamics/static_friction_bits_test.cpp with\n"
           "# FLOCSIM_WRITE_EXPECTED=1.\n"
           "# Written by the build of commit "
        << (std::getenv("FLOCSIM_COMMIT") ? std::getenv("FLOCSIM_COMMIT") : "(not given)")
        << " (Debian 12, GCC 12, Release).\n";
    for (const Case& c : kCases) {
      const Outcome o = run(c, 1);
      out << fmt::format("{} {:016x}\n", c.name, o.hash);
      fmt::print("{}: {} contact-steps released, {} contacts at the end\n", c.name, o.released,
                 o.contacts);
    }
    GTEST_SKIP() << "wrote " << kExpected;
  }
  const auto expected = read_expected();
  for (const Case& c : kCases) {
    ASSERT_TRUE(expected.count(c.name)) << kExpected << " has no line for " << c.name;
    for (const int threads : {1, 2}) {
      const Outcome o = run(c, threads);
      EXPECT_EQ(fmt::format("{:016x}", o.hash), expected.at(c.name))
          << c.name << " on " << threads << " thread(s)";
      // Contacts were released, so the Coulomb law's release path was run (seen: 265 contact-steps
      // at mu_stat = 20, 9316 at 1).
      EXPECT_GT(o.released, 10) << c.name;
    }
  }
}

}  // namespace
}  // namespace flocsim
