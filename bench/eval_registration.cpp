// Registration accuracy on simulated sessions: for each tool and seed, simulate, detect with the
// paper's defaults, register C onto P automatically (SAC-IA + ICP) and from a manual seed (the
// true transform perturbed by 15 degrees about a random axis and 3 cm in a random direction),
// and count the sessions within 5 degrees and 1 cm of model_from_robot. Then the density with
// the seeded registration: how far F's raw maximum (with the peak's minimum evidence) and the
// peak (DensityPeak) lie from the functional point; for the stapler the mean F over the back,
// middle and front thirds of the arm's top.
//   eval_registration [--seeds N] [--trials N] [--tools drill,flashlight,stapler] [--max-tilt DEG]
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <string>
#include <vector>

#include "model/DensityEstimator.h"
#include "model/Error.h"
#include "model/Pipeline.h"
#include "model/Random.h"
#include "sim/SessionSimulator.h"
#include "sim/ToolModel.h"

using namespace actuate;

namespace {

Eigen::Matrix4d perturb(const Eigen::Matrix4d& truth, double deg, double metres, Random& rng) {
  Eigen::Vector3d axis(rng.normal(), rng.normal(), rng.normal());
  axis.normalize();
  Eigen::Vector3d dir(rng.normal(), rng.normal(), rng.normal());
  dir.normalize();
  Eigen::Matrix4d delta = Eigen::Matrix4d::Identity();
  delta.topLeftCorner<3, 3>() = Eigen::AngleAxisd(deg * M_PI / 180, axis).toRotationMatrix();
  delta.topRightCorner<3, 1>() = metres * dir;
  // Perturb in the model frame, about the model origin (on the object).
  return delta * truth;
}

double distanceFrom(const PointCloud& model, std::ptrdiff_t index, const Eigen::Vector3d& p) {
  return index < 0 ? NAN : (model.points[static_cast<std::size_t>(index)] - p).norm();
}

// Mean F over the thirds (back to front) of the stapler's arm top, as the accuracy test takes it.
std::string staplerThirds(const ToolModel& tool, const PointCloud& model, const DensityResult& d) {
  const Eigen::Vector3d along = (tool.functionalPoint - tool.exploreCentre).normalized();
  double lo = INFINITY, hi = -INFINITY;
  for (std::size_t i = 0; i < model.size(); ++i)
    if (model.normals[i].z() > 0.99 && model.points[i].z() > 0.02) {
      lo = std::min(lo, model.points[i].dot(along));
      hi = std::max(hi, model.points[i].dot(along));
    }
  double sum[3] = {0, 0, 0};
  int n[3] = {0, 0, 0};
  for (std::size_t i = 0; i < model.size(); ++i) {
    if (!(model.normals[i].z() > 0.99 && model.points[i].z() > 0.02) || std::isnan(d.F[i])) continue;
    const int third = std::min(2, static_cast<int>(3 * (model.points[i].dot(along) - lo) / (hi - lo)));
    sum[third] += d.F[i];
    ++n[third];
  }
  char text[64];
  std::snprintf(text, sizeof text, " thirds %.2f %.2f %.2f", sum[0] / n[0], sum[1] / n[1], sum[2] / n[2]);
  return text;
}

}  // namespace

int main(int argc, char** argv) {
  int seeds = 10, trials = 120;
  double maxTilt = RegistrationParams{}.maxTiltDeg;
  std::vector<std::string> tools = {"drill", "flashlight", "stapler"};
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--seeds")) seeds = std::atoi(argv[i + 1]);
    if (!std::strcmp(argv[i], "--trials")) trials = std::atoi(argv[i + 1]);
    if (!std::strcmp(argv[i], "--max-tilt")) maxTilt = std::atof(argv[i + 1]);
    if (!std::strcmp(argv[i], "--tools")) {
      tools.clear();
      std::string s = argv[i + 1];
      for (std::size_t p = 0; p != std::string::npos;) {
        const std::size_t q = s.find(',', p);
        tools.push_back(s.substr(p, q == std::string::npos ? q : q - p));
        p = q == std::string::npos ? q : q + 1;
      }
    }
  }
  RegistrationParams rp;
  rp.maxTiltDeg = maxTilt;
  const DensityParams dp;
  std::printf("tool        seed | auto: rot(deg) trans(mm) fit(mm^2)    s | seeded: rot trans    s |"
              " F max, peak to functional (mm)\n");
  for (const auto& name : tools) {
    const ToolModel tool = builtinToolModel(name);
    SamplingOptions so;
    so.count = 20000;
    const PointCloud P = sampleSurface(tool.mesh, so);
    int autoOk = 0, seededOk = 0;
    double autoSeconds = 0, seededSeconds = 0, maxSum = 0, peakSum = 0, peakWorst = 0;
    for (int seed = 1; seed <= seeds; ++seed) {
      SimulatorParams sim;
      sim.trials = trials;
      sim.seed = static_cast<std::uint64_t>(seed);
      const Session session = simulateSession(tool, sim);
      const Eigen::Matrix4d truth = session.groundTruth->modelFromRobot;
      Pipeline pipeline(session, P);
      pipeline.detect(DetectionParams{});
      // A registration that refuses (SAC-IA without a hypothesis) counts as a failure, with
      // its reason, and the seeded run still goes ahead.
      RegistrationResult a;
      std::string refused;
      try {
        a = pipeline.registerEvents(rp);
      } catch (const Error& e) {
        refused = e.what();
        a.transform.setConstant(std::numeric_limits<double>::quiet_NaN());
      }
      const double ar = rotationErrorDeg(a.transform, truth), at = translationError(a.transform, truth);
      autoOk += (refused.empty() && ar <= 5 && at <= 0.01) ? 1 : 0;
      autoSeconds += a.seconds;
      if (!refused.empty()) std::printf("%-10s %5d | automatic refused: %s\n", name.c_str(), seed, refused.c_str());
      Random rng(static_cast<std::uint64_t>(1000 + seed));
      ManualSeed ms;
      ms.transform = perturb(truth, 15, 0.03, rng);
      const RegistrationResult s = pipeline.registerEvents(rp, ms);
      const double sr = rotationErrorDeg(s.transform, truth), st = translationError(s.transform, truth);
      seededOk += (sr <= 5 && st <= 0.01) ? 1 : 0;
      seededSeconds += s.seconds;
      // Density with the seeded result: F's raw maximum and the peak.
      const DensityResult& d = pipeline.density(dp);
      std::ptrdiff_t raw = -1;
      for (std::size_t i = 0; i < P.size(); ++i)
        if (d.nPlus[i] + d.nMinus[i] >= static_cast<std::uint32_t>(dp.peakMinEvidence) &&
            (raw < 0 || d.F[i] > d.F[static_cast<std::size_t>(raw)]))
          raw = static_cast<std::ptrdiff_t>(i);
      const double maxDist = distanceFrom(P, raw, tool.functionalPoint);
      const double peakDist = distanceFrom(P, d.peak.index, tool.functionalPoint);
      maxSum += maxDist;
      peakSum += peakDist;
      peakWorst = std::max(peakWorst, peakDist);
      std::printf("%-10s %5d | %8.2f %9.1f %9.2f %5.1f | %6.2f %6.1f %4.1f | %5.1f %5.1f%s\n", name.c_str(), seed,
                  ar, at * 1000, a.fitness * 1e6, a.seconds, sr, st * 1000, s.seconds, maxDist * 1000,
                  peakDist * 1000, name == "stapler" ? staplerThirds(tool, P, d).c_str() : "");
      std::fflush(stdout);
    }
    std::printf("%s: automatic %d/%d within 5 deg and 1 cm (mean %.1f s), seeded %d/%d (mean %.1f s); "
                "F max %.0f mm, peak %.0f mm (worst %.0f mm) from the functional point on average\n",
                name.c_str(), autoOk, seeds, autoSeconds / seeds, seededOk, seeds, seededSeconds / seeds,
                1000 * maxSum / seeds, 1000 * peakSum / seeds, 1000 * peakWorst);
  }
  return 0;
}
