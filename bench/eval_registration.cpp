// Registration accuracy on simulated sessions: for each tool and seed, simulate, detect with the
// paper's defaults, register C onto P automatically (SAC-IA + ICP) and from a manual seed (the
// true transform perturbed by 15 degrees about a random axis and 3 cm in a random direction),
// and count the sessions within 5 degrees and 1 cm of model_from_robot.
//   eval_registration [--seeds N] [--trials N] [--tools drill,flashlight,stapler]
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "model/DensityEstimator.h"
#include "model/Pipeline.h"
#include "model/Random.h"
#include "model/SessionSimulator.h"
#include "model/ToolModel.h"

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

}  // namespace

int main(int argc, char** argv) {
  int seeds = 10, trials = 120;
  std::vector<std::string> tools = {"drill", "flashlight", "stapler"};
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--seeds")) seeds = std::atoi(argv[i + 1]);
    if (!std::strcmp(argv[i], "--trials")) trials = std::atoi(argv[i + 1]);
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
  std::printf("tool        seed  auto: rot(deg) trans(mm) fit(mm^2) s   | seeded: rot trans     | F-peak to functional (mm)\n");
  for (const auto& name : tools) {
    const ToolModel tool = builtinToolModel(name);
    SamplingOptions so;
    so.count = 20000;
    const PointCloud P = sampleSurface(tool.mesh, so);
    int autoOk = 0, seededOk = 0;
    double autoSeconds = 0;
    for (int seed = 1; seed <= seeds; ++seed) {
      SimulatorParams sim;
      sim.trials = trials;
      sim.seed = static_cast<std::uint64_t>(seed);
      const Session session = simulateSession(tool, sim);
      const Eigen::Matrix4d truth = session.groundTruth->modelFromRobot;
      Pipeline pipeline(session, P);
      pipeline.detect(DetectionParams{});
      RegistrationParams rp;
      const RegistrationResult a = pipeline.registerEvents(rp);
      const double ar = rotationErrorDeg(a.transform, truth), at = translationError(a.transform, truth);
      autoOk += (ar <= 5 && at <= 0.01) ? 1 : 0;
      autoSeconds += a.seconds;
      Random rng(static_cast<std::uint64_t>(1000 + seed));
      ManualSeed ms;
      ms.transform = perturb(truth, 15, 0.03, rng);
      const RegistrationResult s = pipeline.registerEvents(rp, ms);
      const double sr = rotationErrorDeg(s.transform, truth), st = translationError(s.transform, truth);
      seededOk += (sr <= 5 && st <= 0.01) ? 1 : 0;
      // Density peak with the seeded result.
      const DensityResult& d = pipeline.density(DensityParams{});
      double bestF = -1, peakDist = NAN;
      for (std::size_t i = 0; i < P.size(); ++i)
        if (d.nPlus[i] + d.nMinus[i] >= 5 && d.F[i] > bestF) {
          bestF = d.F[i];
          peakDist = (P.points[i] - tool.functionalPoint).norm();
        }
      std::printf("%-10s %5d  %8.2f %9.1f %9.2f %5.1f | %6.2f %6.1f | %.1f (F %.2f)\n", name.c_str(),
                  seed, ar, at * 1000, a.fitness * 1e6, a.seconds, sr, st * 1000, peakDist * 1000, bestF);
      std::fflush(stdout);
    }
    std::printf("%s: automatic %d/%d within 5 deg and 1 cm (mean %.1f s), seeded %d/%d\n", name.c_str(),
                autoOk, seeds, autoSeconds / seeds, seededOk, seeds);
  }
  return 0;
}
