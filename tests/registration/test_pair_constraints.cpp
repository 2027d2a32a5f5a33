// Point pairs as constraints of a seeded refinement (RegistrationInput::pairs): ground truth from
// a known transform on a box model, contacts placed by hand on its faces.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "model/Error.h"
#include "model/Random.h"
#include "model/Registration.h"
#include "tests/registration/TestPoses.h"

using namespace actuate;
using actuate::test::apply;
using actuate::test::boxMesh;
using actuate::test::pose;

namespace {

// A bar 24 x 6 x 4 cm along x; robot -> model is `truth`.
const Eigen::Vector3d kBar(0.24, 0.06, 0.04);
const Eigen::Matrix4d kTruth = pose({1, 2, 3}, 35, {0.4, -0.1, 0.25});

// Contacts in the robot frame: model points of the bar's faces (with their outward normals)
// mapped by truth^-1, with Gaussian noise of 0.3 mm. `ends`: also on the +x end face, which
// fixes the slide along x; without it the contacts lie on the top and the +y side only and
// leave that slide free.
RegistrationInput barContacts(bool ends) {
  RegistrationInput in;
  Random rng(11);
  const Eigen::Matrix4d toRobot = kTruth.inverse();
  const Eigen::Matrix3d r = toRobot.topLeftCorner<3, 3>();
  const Eigen::Vector3d h = kBar / 2;
  auto add = [&](const Eigen::Vector3d& p, const Eigen::Vector3d& n) {
    const Eigen::Vector3d noise(rng.normal(0, 0.0003), rng.normal(0, 0.0003), rng.normal(0, 0.0003));
    in.contacts.points.push_back(apply(toRobot, p) + noise);
    in.contacts.normals.push_back(r * n);
  };
  for (int i = 0; i < 150; ++i) {
    add({rng.uniform(-0.05, 0.05), rng.uniform(-h.y() + 0.005, h.y() - 0.005), h.z()}, {0, 0, 1});
    add({rng.uniform(-0.05, 0.05), h.y(), rng.uniform(-h.z() + 0.005, h.z() - 0.005)}, {0, 1, 0});
    if (ends) add({h.x(), rng.uniform(-h.y() + 0.005, h.y() - 0.005), rng.uniform(-h.z() + 0.005, h.z() - 0.005)}, {1, 0, 0});
  }
  return in;
}

// A pair picked on the model at `target` (model frame), its event-cloud point where the truth
// puts it, off by `pick` (robot frame).
PointPair truePair(const Eigen::Vector3d& target, const Eigen::Vector3d& pick = Eigen::Vector3d::Zero()) {
  return {apply(kTruth.inverse(), target) + pick, target};
}

struct Fixture {
  Registration reg;
  RegistrationParams params;
  Fixture() {
    SamplingOptions o;
    o.count = 30000;
    reg.setTarget(sampleSurface(boxMesh(kBar), o));
  }
};

bool sameBits(const Eigen::Matrix4d& a, const Eigen::Matrix4d& b) {
  return std::memcmp(a.data(), b.data(), sizeof(double) * 16) == 0;
}

}  // namespace

// (a) The contacts on the top and one side leave the slide along the bar free. From a seed
// 12 mm down that slide (and turned 2 degrees), plain ICP fixes what the contacts fix and keeps
// the slide; three correct pairs (picked within 0.5 mm) bring the result to the truth.
TEST(PairConstraints, ThreePairsHoldASlideThatIcpLeavesFree) {
  Fixture f;
  RegistrationInput in = barContacts(false);
  const Eigen::Matrix4d seed = pose({0, 0, 1}, 2, {0.012, 0, 0}) * kTruth;

  const RegistrationResult plain = f.reg.align(in, f.params, &seed);
  const double plainError = translationError(plain.transform, kTruth);
  // The analysis of the plain result reports the slide it could not fix.
  bool slideFree = false;
  for (const auto& d : plain.unconstrained)
    slideFree = slideFree || (d.type == UnconstrainedDirection::Type::Translation && std::abs(d.axis.x()) > 0.9);
  EXPECT_TRUE(slideFree);

  in.pairs = {truePair({-0.1, 0.0, 0.02}, {0.0004, -0.0002, 0.0003}),
              truePair({0.1, 0.03, 0.0}, {-0.0003, 0.0004, 0.0001}),
              truePair({0.0, -0.03, -0.01}, {0.0002, 0.0003, -0.0004})};
  const RegistrationResult held = f.reg.align(in, f.params, &seed);
  const double heldError = translationError(held.transform, kTruth);
  std::printf("seed %.2f mm off; plain ICP %.2f mm, %.2f deg off; with 3 pairs %.2f mm, %.3f deg off\n",
              translationError(seed, kTruth) * 1000, plainError * 1000, rotationErrorDeg(plain.transform, kTruth),
              heldError * 1000, rotationErrorDeg(held.transform, kTruth));
  EXPECT_GT(plainError, 0.005) << "plain ICP was expected to keep the seed's slide";
  EXPECT_LT(heldError, 0.002);
  EXPECT_LT(rotationErrorDeg(held.transform, kTruth), 0.5);
  EXPECT_FALSE(held.pairsRefused);
  ASSERT_EQ(held.pairResiduals.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    const Eigen::Vector3d moved = apply(held.transform, in.pairs[i].source);
    EXPECT_DOUBLE_EQ(held.pairResiduals[i], (moved - in.pairs[i].target).norm());
    EXPECT_LT(held.pairResiduals[i], 0.002);
  }
  EXPECT_NE(held.message.find("3 point pair(s) as constraints"), std::string::npos) << held.message;
}

// (b) Contacts on three faces fix the pose. The fourth pair's model point is 3 cm off where the
// contacts put it: the refinement would leave it 3 cm off, beyond twice its residual at the
// seed (the pairs' fit), so it is refused: the seed comes back, and the message names pair 4
// with both residuals.
TEST(PairConstraints, APairThatDisagreesWithTheContactsIsRefused) {
  Fixture f;
  RegistrationInput in = barContacts(true);
  in.pairs = {truePair({-0.11, 0.0, 0.02}), truePair({-0.1, 0.03, 0.0}), truePair({-0.09, -0.03, -0.01})};
  PointPair wrong = truePair({0.11, 0.0, 0.02});
  wrong.target += Eigen::Vector3d(0, 0.03, 0);
  in.pairs.push_back(wrong);
  const PairFit fit = fitRigidFromPairs(in.pairs);
  const Eigen::Matrix4d seed = fit.transform;
  // The fit leans towards the far pair: its residual at the seed is well under half of 3 cm.
  ASSERT_LT(fit.residuals[3], 0.012);

  const RegistrationResult r = f.reg.align(in, f.params, &seed);
  std::printf("pair 4 at the seed %.2f mm; message: %s\n", fit.residuals[3] * 1000, r.message.c_str());
  EXPECT_TRUE(r.pairsRefused);
  EXPECT_TRUE(sameBits(r.transform, seed));
  EXPECT_NE(r.message.find("pair 4 from "), std::string::npos) << r.message;
  EXPECT_EQ(r.message.find("pair 1 from "), std::string::npos) << r.message;
  EXPECT_NE(r.message.find(" mm at the seed to "), std::string::npos) << r.message;
  ASSERT_EQ(r.pairResiduals.size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) EXPECT_NEAR(r.pairResiduals[i], fit.residuals[i], 1e-9);

  // The same pairs with the wrong one corrected are kept, and the result is the truth.
  in.pairs[3] = truePair({0.11, 0.0, 0.02});
  const RegistrationResult ok = f.reg.align(in, f.params, &seed);
  EXPECT_FALSE(ok.pairsRefused) << ok.message;
  EXPECT_LT(translationError(ok.transform, kTruth), 0.002);
}

// (c) Without pairs nothing changes: the result is bit for bit the one of the overload without
// RegistrationInput's pairs, and an unseeded registration ignores pairs (reporting only their
// residuals).
TEST(PairConstraints, WithoutPairsTheResultIsUnchanged) {
  Fixture f;
  const RegistrationInput in = barContacts(false);
  const Eigen::Matrix4d seed = pose({0, 0, 1}, 2, {0.012, 0, 0}) * kTruth;
  const RegistrationResult a = f.reg.align(in.contacts, f.params, &seed);
  const RegistrationResult b = f.reg.align(in, f.params, &seed);
  EXPECT_TRUE(sameBits(a.transform, b.transform));
  EXPECT_TRUE(b.pairResiduals.empty());
  EXPECT_FALSE(b.pairsRefused);
  EXPECT_EQ(b.message.find("point pair"), std::string::npos) << b.message;
  // ... and not the pair-constrained result.
  RegistrationInput withPairs = in;
  withPairs.pairs = {truePair({-0.1, 0.0, 0.02}), truePair({0.1, 0.03, 0.0}), truePair({0.0, -0.03, -0.01})};
  EXPECT_FALSE(sameBits(f.reg.align(withPairs, f.params, &seed).transform, b.transform));

  RegistrationParams icp = f.params;
  icp.method = RegistrationParams::Method::Icp;
  icp.seedSpreadDeg = 0;  // one start from the identity, far from the truth: the result does not matter
  const RegistrationResult unseeded = f.reg.align(in, icp);
  const RegistrationResult unseededWithPairs = f.reg.align(withPairs, icp);
  EXPECT_TRUE(sameBits(unseeded.transform, unseededWithPairs.transform));
  EXPECT_FALSE(unseededWithPairs.pairsRefused);
  EXPECT_EQ(unseededWithPairs.pairResiduals.size(), 3u);
}

TEST(PairConstraints, BadPairParametersAreErrors) {
  Fixture f;
  RegistrationInput in = barContacts(false);
  in.pairs = {truePair({-0.1, 0.0, 0.02}), truePair({0.1, 0.03, 0.0}), truePair({0.0, -0.03, -0.01})};
  const Eigen::Matrix4d seed = kTruth;
  RegistrationParams p = f.params;
  p.pairSigma = 0;
  EXPECT_THROW(f.reg.align(in, p, &seed), Error);
  p = f.params;
  p.pairTolerance = -0.001;
  EXPECT_THROW(f.reg.align(in, p, &seed), Error);
  in.pairs[1].target.x() = std::nan("");
  EXPECT_THROW(f.reg.align(in, f.params, &seed), Error);
}
