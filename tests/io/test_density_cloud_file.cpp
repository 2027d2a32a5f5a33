// density.ply's evidence and F_spread (issue 16): written and read back; a file written before
// them still reads. And the pair parameters of the registration group of the parameters JSON.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "io/ParamsJson.h"
#include "io/ResultReader.h"
#include "io/ResultWriter.h"
#include "model/ColorMap.h"
#include "model/Error.h"
#include "tests/io/SessionTestUtil.h"

namespace actuate::test {
namespace {

const float kNan = std::numeric_limits<float>::quiet_NaN();

// Four model points: F defined with a spread, defined with none, undefined, defined (n+ only).
void fourPoints(PointCloud& model, DensityResult& d) {
  model.points = {{0, 0, 0}, {0.01, 0, 0}, {0, 0.02, 0}, {0, 0, 0.03}};
  d.F = {0.25f, 1.0f, kNan, 0.5f};
  d.nPlus = {1, 3, 0, 7};
  d.nMinus = {3, 0, 0, 7};
  d.spread = {0.125f, 0.0f, kNan, 0.375f};
}

bool sameFloat(double a, double b) { return a == b || (std::isnan(a) && std::isnan(b)); }

}  // namespace

TEST(DensityCloudFile, EvidenceAndSpreadRoundTrip) {
  const fs::path dir = scratchFolder();
  PointCloud model;
  DensityResult d;
  fourPoints(model, d);
  writeDensityCloud(model, d, ColorMap::byName("viridis"), dir / "density.ply");
  const DensityCloud c = readDensityCloudPly(dir / "density.ply");
  ASSERT_EQ(c.evidence.size(), 4u);
  ASSERT_EQ(c.spread.size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(c.evidence[i], static_cast<int>(d.nPlus[i] + d.nMinus[i])) << i;
    EXPECT_TRUE(sameFloat(c.spread[i], d.spread[i])) << i << ": " << c.spread[i];
    EXPECT_TRUE(sameFloat(c.F[i], d.F[i])) << i;
  }
  // The header states the two new properties with their types, after the colours.
  const std::string text = readText(dir / "density.ply");
  const std::string header = text.substr(0, text.find("end_header"));
  EXPECT_NE(header.find("property uchar blue\nproperty int evidence\nproperty float F_spread\n"),
            std::string::npos)
      << header;

  // Without a spread (no registration analysed): F_spread is NaN everywhere, evidence is there.
  d.spread.clear();
  writeDensityCloud(model, d, ColorMap::byName("viridis"), dir / "nospread.ply");
  const DensityCloud n = readDensityCloudPly(dir / "nospread.ply");
  ASSERT_EQ(n.spread.size(), 4u);
  for (double s : n.spread) EXPECT_TRUE(std::isnan(s));
  EXPECT_EQ(n.evidence[3], 14);

  // A spread of the wrong size is refused, naming the file.
  d.spread = {0.0f};
  try {
    writeDensityCloud(model, d, ColorMap::byName("viridis"), dir / "bad.ply");
    ADD_FAILURE() << "accepted a spread of 1 value for 4 points";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.ply"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("spread has 1 values for 4 model points"), std::string::npos) << e.what();
  }
}

// A density cloud written before issue 16 (no evidence, no F_spread; ASCII here) still loads,
// with both left empty.
TEST(DensityCloudFile, AFileWithoutTheNewFieldsStillReads) {
  const fs::path dir = scratchFolder();
  writeText(dir / "old.ply",
            "ply\nformat ascii 1.0\nelement vertex 2\nproperty double x\nproperty double y\n"
            "property double z\nproperty float F\nproperty int n_plus\nproperty int n_minus\n"
            "end_header\n0 0 0 0.5 1 1\n0.1 0 0 nan 0 0\n");
  const DensityCloud c = readDensityCloudPly(dir / "old.ply");
  ASSERT_EQ(c.points.size(), 2u);
  EXPECT_EQ(c.nPlus[0], 1);
  EXPECT_TRUE(c.evidence.empty());
  EXPECT_TRUE(c.spread.empty());
}

TEST(ParamsJson, PairSigmaAndToleranceRoundTripAndMustBePositive) {
  PipelineParams p;
  p.registration.pairSigma = 0.0015;
  p.registration.pairTolerance = 0.0125;
  PipelineParams read;
  pipelineParamsFromJson(pipelineParamsToJson(p), "test", read);
  EXPECT_EQ(read.registration.pairSigma, 0.0015);
  EXPECT_EQ(read.registration.pairTolerance, 0.0125);
  for (const char* key : {"pair_sigma", "pair_tolerance"})
    for (const char* value : {"-0.001", "0"}) {
      const std::string text = std::string(R"({"registration": {")") + key + "\": " + value + "}}";
      PipelineParams q;
      try {
        pipelineParamsFromJson(text, "params.json", q);
        ADD_FAILURE() << "accepted " << text;
      } catch (const FileError& e) {
        EXPECT_NE(std::string(e.what()).find(std::string("registration.") + key), std::string::npos)
            << e.what();
        EXPECT_NE(std::string(e.what()).find("must be positive"), std::string::npos) << e.what();
      }
    }
}

}  // namespace actuate::test
