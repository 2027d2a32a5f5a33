// A+/A- points only where the actuation array touched (issue 15), the old point as an option,
// and the option's params-JSON key.
#include <gtest/gtest.h>

#include <string>

#include "SyntheticSession.h"
#include "io/ParamsJson.h"
#include "model/Error.h"
#include "model/EventDetector.h"

namespace actuate {
namespace {

// Two trials on the exact session: in trial 0 f3 presses eight cells from 4.0 s until the
// actuation stage ends, in trial 1 it touches nothing. No sound: both would go to A-.
Session twoTrials() {
  Session s = testing::exactSession(16.0, {{0, 3.0, 5.0, 5.0, 6.5}, {1, 9.0, 11.0, 11.0, 12.5}});
  for (std::size_t k = 0; k < s.tactile.times.size(); ++k) {
    const double t = s.tactile.times[k];
    if (t < 4.0 || t > 6.5) continue;
    for (int cell : {7, 8, 9, 10, 13, 14, 15, 16})
      s.tactile.values[k * 24 + static_cast<std::size_t>(cell)] = 700.0f;
  }
  return s;
}

TEST(ActuationPoint, ATrialWithoutAnActuationArrayContactGivesNoPointUnlessAsked) {
  const Session s = twoTrials();
  EventDetector detector(s);
  DetectionParams params;
  const DetectionResult r = detector.detect(params);
  ASSERT_EQ(r.trials.size(), 2u);
  ASSERT_TRUE(r.trials[0].touches[0].touched);
  ASSERT_FALSE(r.trials[1].touches[0].touched);
  EXPECT_TRUE(r.clouds.positive.empty());
  ASSERT_EQ(r.clouds.negative.size(), 1u);
  EXPECT_EQ(r.clouds.negative[0].trial, 0);

  params.actuationPointWithoutTouch = true;
  const DetectionResult old = detector.detect(params);
  ASSERT_EQ(old.clouds.negative.size(), 2u);
  EXPECT_EQ(old.clouds.negative[0].trial, 0);
  EXPECT_EQ(old.clouds.negative[1].trial, 1);
  // The array's centre under its (fixed) pose.
  const Pose pose = s.poses.at("f3").at(11.0);
  EXPECT_LT((old.clouds.negative[1].position - pose.position).norm(), 1e-12);
  // The touching trial's point is the same either way.
  EXPECT_EQ(old.clouds.negative[0].position, r.clouds.negative[0].position);
}

TEST(ActuationPoint, TheOptionReadsAndWritesAsJson) {
  DetectionParams p;
  EXPECT_FALSE(p.actuationPointWithoutTouch);
  detectionParamsFromJson(R"({"actuation_point_without_touch": true})", "p.json", p);
  EXPECT_TRUE(p.actuationPointWithoutTouch);
  DetectionParams back;
  detectionParamsFromJson(detectionParamsToJson(p), "p.json", back);
  EXPECT_TRUE(back.actuationPointWithoutTouch);
  p.actuationPointWithoutTouch = false;
  back.actuationPointWithoutTouch = true;
  detectionParamsFromJson(detectionParamsToJson(p), "p.json", back);
  EXPECT_FALSE(back.actuationPointWithoutTouch);
  try {
    detectionParamsFromJson(R"({"detection": {"actuation_point_without_touch": 1}})", "p.json", p);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(
                  "p.json: detection.actuation_point_without_touch: expected true or false"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace actuate
