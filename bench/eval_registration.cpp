// Registration methods side by side on the same simulated sessions (issue 14, section 4). Each
// row is a tool and a trial count; each session of a row (seeds 1..N) is simulated and detected
// once (the paper's detection defaults) and every method registers the same event clouds:
//   sac-ia+icp            the paper's method
//   fpcs+icp              PCL's 4PCS candidates, then ICP (Registration's Method::FpcsIcp)
//   fpcs-direct           the bench's own: model/Fpcs.h candidates, ICP from each (no spread),
//                         the lowest truncated error wins (to measure 4PCS apart from Registration)
//   global                the global search with contact normals and free space
//   global-no-normals     useNormals = false
//   global-no-free-space  useFreeSpace = false
//   global-points         neither
// Columns, counted over the seeds:
//   within   rotation within 5 deg and translation within 1 cm of model_from_robot
//   ADD-S    ADD-S of the error (mean distance from each moved model point to the nearest
//            model point) under 5 mm
//   right/along  right (within, or ADD-S < 5 mm with the functional point moved < 1 cm), or the
//            error lies along the reported unconstrained directions: each removed in turn (a
//            rotation's twist about its axis through its point, a translation's component along
//            its axis), each within its range (+ 5 deg or 1 cm; unbounded: any), and what is left
//            within 5 deg / 1 cm
//   truth in hyp  some hypothesis (the transform when there are none) within 5 deg / 1 cm
//   conf wrong    confident and not right
//   time     mean wall-clock seconds of the registration call (the model's distance field is
//            built per session, so included)
// A registration that throws counts as wrong everywhere, with its reason printed.
//   eval_registration [--seeds N] [--rows drill:20,drill:40,...] [--methods a,b,...] [--csv FILE]
//                     [--max-tilt DEG]   (the upright prior, RegistrationParams::maxTiltDeg, for every method)
#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <map>
#include <string>
#include <tuple>
#include <vector>

#include "model/Error.h"
#include "model/Fpcs.h"
#include "model/Pipeline.h"
#include "model/Registration.h"
#include "sim/SessionSimulator.h"
#include "sim/ToolModel.h"

using namespace actuate;

namespace {

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  for (std::size_t p = 0; p <= s.size();) {
    const std::size_t q = s.find(sep, p);
    out.push_back(s.substr(p, q == std::string::npos ? std::string::npos : q - p));
    if (q == std::string::npos) break;
    p = q + 1;
  }
  return out;
}

[[noreturn]] void usage(const std::string& problem) {
  std::fprintf(stderr,
               "eval_registration: %s\nusage: eval_registration [--seeds N] [--rows TOOL:TRIALS,...] "
               "[--methods M,...] [--csv FILE] [--max-tilt DEG]\n",
               problem.c_str());
  std::exit(2);
}

const std::vector<std::string> kAllMethods = {"sac-ia+icp", "fpcs+icp", "fpcs-direct", "global",
                                              "global-no-normals", "global-no-free-space", "global-points"};

double maxTiltDeg = RegistrationParams{}.maxTiltDeg;

RegistrationParams paramsFor(const std::string& method) {
  RegistrationParams p;
  p.maxTiltDeg = maxTiltDeg;
  if (method == "sac-ia+icp") p.method = RegistrationParams::Method::SacIaIcp;
  if (method == "fpcs+icp") p.method = RegistrationParams::Method::FpcsIcp;
  if (method.rfind("global", 0) == 0) p.method = RegistrationParams::Method::Global;
  if (method == "global-no-normals" || method == "global-points") p.useNormals = false;
  if (method == "global-no-free-space" || method == "global-points") p.useFreeSpace = false;
  return p;
}

// Nearest-point distances to the model cloud on a uniform grid.
class NearestGrid {
 public:
  NearestGrid(const std::vector<Eigen::Vector3d>& points, double cell) : points_(points), cell_(cell) {
    for (std::size_t i = 0; i < points.size(); ++i) cells_[key(points[i])].push_back(i);
  }
  double distance(const Eigen::Vector3d& q) const {
    const auto k = key(q);
    double best = std::numeric_limits<double>::infinity();
    for (int ring = 0; ring < 200; ++ring) {
      // Every point outside the rings searched so far is at least ring * cell away.
      if (best <= (ring - 1) * cell_) break;
      for (int dx = -ring; dx <= ring; ++dx)
        for (int dy = -ring; dy <= ring; ++dy)
          for (int dz = -ring; dz <= ring; ++dz) {
            if (std::max({std::abs(dx), std::abs(dy), std::abs(dz)}) != ring) continue;
            const auto it = cells_.find({std::get<0>(k) + dx, std::get<1>(k) + dy, std::get<2>(k) + dz});
            if (it == cells_.end()) continue;
            for (std::size_t i : it->second) best = std::min(best, (points_[i] - q).norm());
          }
    }
    return best;
  }

 private:
  using Key = std::tuple<long, long, long>;
  Key key(const Eigen::Vector3d& p) const {
    return {static_cast<long>(std::floor(p.x() / cell_)), static_cast<long>(std::floor(p.y() / cell_)),
            static_cast<long>(std::floor(p.z() / cell_))};
  }
  const std::vector<Eigen::Vector3d>& points_;
  double cell_;
  std::map<Key, std::vector<std::size_t>> cells_;
};

bool within(const Eigen::Matrix4d& estimate, const Eigen::Matrix4d& truth) {
  return rotationErrorDeg(estimate, truth) <= 5 && translationError(estimate, truth) <= 0.01;
}

Eigen::Matrix4d rotationAbout(const Eigen::Vector3d& axis, const Eigen::Vector3d& point, double angle) {
  Eigen::Matrix4d t = Eigen::Matrix4d::Identity();
  const Eigen::Matrix3d r = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
  t.topLeftCorner<3, 3>() = r;
  t.topRightCorner<3, 1>() = point - r * point;
  return t;
}

// The error E = estimate * truth^-1 (model frame) with each reported direction's component
// removed in turn; true when every component is within its range (+ tolerance) and the rest is
// within 5 deg / 1 cm.
bool alongReported(const Eigen::Matrix4d& estimate, const Eigen::Matrix4d& truth,
                   const std::vector<UnconstrainedDirection>& directions) {
  Eigen::Matrix4d e = estimate * truth.inverse();
  for (const auto& d : directions) {
    const Eigen::Vector3d a = d.axis.normalized();
    if (d.type == UnconstrainedDirection::Type::Rotation) {
      const Eigen::Quaterniond q(Eigen::Matrix3d(e.topLeftCorner<3, 3>()));
      double angle = 2 * std::atan2(q.vec().dot(a), q.w());  // the twist about a
      if (angle > M_PI) angle -= 2 * M_PI;
      if (angle < -M_PI) angle += 2 * M_PI;
      if (d.range && std::abs(angle) * 180 / M_PI > *d.range + 5) return false;
      e = rotationAbout(a, d.point, -angle) * e;
    } else {
      const double along = e.topRightCorner<3, 1>().dot(a);
      if (d.range && std::abs(along) > *d.range + 0.01) return false;
      e.topRightCorner<3, 1>() -= along * a;
    }
  }
  return within(e * truth, truth);
}

struct Tally {
  int sessions = 0, within = 0, addS = 0, rightOrAlong = 0, truthInHypotheses = 0, confidentWrong = 0;
  int failed = 0;
  double seconds = 0, fieldSeconds = 0;
};

// The bench's own 4PCS + ICP (fpcs-direct).
RegistrationResult fpcsDirect(const RegistrationInput& input, const PointCloud& model, Registration& reg) {
  const auto start = std::chrono::steady_clock::now();
  const std::vector<FpcsCandidate> candidates = fpcsCandidates(input.contacts, model, FpcsParams{});
  if (candidates.empty()) throw Error("4PCS found no candidate");
  RegistrationParams p;
  p.method = RegistrationParams::Method::Icp;
  p.seedSpreadDeg = 0;
  RegistrationResult best;
  double bestError = std::numeric_limits<double>::infinity();
  for (const auto& c : candidates) {
    const RegistrationResult r = reg.align(input, p, &c.transform);
    if (r.sacError < bestError) {
      bestError = r.sacError;
      best = r;
    }
  }
  best.hypotheses.clear();
  for (const auto& c : candidates) {
    PoseHypothesis h;
    h.transform = c.transform;
    h.inlierFraction = c.inlierFraction;
    best.hypotheses.push_back(h);
  }
  best.hypotheses.insert(best.hypotheses.begin(), PoseHypothesis{best.transform});
  best.confident = false;
  best.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return best;
}

}  // namespace

int main(int argc, char** argv) {
  int seeds = 10;
  std::vector<std::pair<std::string, int>> rows = {{"drill", 20},      {"drill", 40},   {"drill", 120},
                                                   {"flashlight", 60}, {"flashlight", 120},
                                                   {"stapler", 60},    {"stapler", 120}};
  std::vector<std::string> methods = {"sac-ia+icp", "fpcs+icp", "global", "global-no-normals",
                                      "global-no-free-space", "global-points"};
  std::string csvPath;
  for (int i = 1; i < argc; i += 2) {
    const std::string flag = argv[i];
    if (i + 1 >= argc) usage(flag + " needs a value");
    const std::string value = argv[i + 1];
    if (flag == "--seeds") {
      seeds = std::atoi(value.c_str());
      if (seeds < 1) usage("--seeds must be a positive integer (got '" + value + "')");
    } else if (flag == "--methods") {
      methods = split(value, ',');
      for (const auto& m : methods)
        if (std::find(kAllMethods.begin(), kAllMethods.end(), m) == kAllMethods.end())
          usage("--methods: unknown method '" + m + "'");
    } else if (flag == "--rows") {
      rows.clear();
      for (const auto& r : split(value, ',')) {
        const auto parts = split(r, ':');
        const int trials = parts.size() == 2 ? std::atoi(parts[1].c_str()) : 0;
        if (parts.size() != 2 || trials < 1) usage("--rows: '" + r + "' is not TOOL:TRIALS");
        rows.push_back({parts[0], trials});
      }
    } else if (flag == "--max-tilt") {
      maxTiltDeg = std::atof(value.c_str());
    } else if (flag == "--csv") {
      csvPath = value;
    } else {
      usage("unknown option " + flag);
    }
  }
  std::FILE* csv = nullptr;
  if (!csvPath.empty()) {
    csv = std::fopen(csvPath.c_str(), "w");
    if (!csv) usage("--csv: cannot write '" + csvPath + "'");
    std::fprintf(csv, "tool,trials,seed,method,rotation_deg,translation_mm,add_s_mm,functional_mm,within,right,"
                      "right_or_along,truth_in_hypotheses,hypotheses,unconstrained,confident,seconds,field_seconds,"
                      "error\n");
  }

  std::map<std::pair<std::size_t, std::string>, Tally> tallies;
  for (std::size_t row = 0; row < rows.size(); ++row) {
    const auto& [name, trials] = rows[row];
    ToolModel tool;
    try {
      tool = builtinToolModel(name);
    } catch (const Error& e) {
      usage(std::string("--rows: ") + e.what());
    }
    SamplingOptions so;
    so.count = 20000;
    const PointCloud P = sampleSurface(tool.mesh, so);
    const NearestGrid grid(P.points, 0.005);
    for (int seed = 1; seed <= seeds; ++seed) {
      SimulatorParams sim;
      sim.trials = trials;
      sim.seed = static_cast<std::uint64_t>(seed);
      const Session session = simulateSession(tool, sim);
      const Eigen::Matrix4d truth = session.groundTruth->modelFromRobot;
      Pipeline pipeline(session, P);
      const DetectionResult& detection = pipeline.detect(DetectionParams{});
      const RegistrationInput input = registrationInput(detection.clouds);
      Registration direct;  // fpcs-direct's ICP
      bool directTarget = false;
      for (const auto& method : methods) {
        Tally& t = tallies[{row, method}];
        ++t.sessions;
        RegistrationResult r;
        std::string failure;
        const auto start = std::chrono::steady_clock::now();
        try {
          if (method == "fpcs-direct") {
            if (!directTarget) direct.setTarget(P);
            directTarget = true;
            r = fpcsDirect(input, P, direct);
          } else {
            r = pipeline.registerEvents(paramsFor(method));
          }
        } catch (const Error& e) {
          failure = e.what();
        }
        const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        t.seconds += seconds;
        t.fieldSeconds += r.fieldSeconds;
        if (!failure.empty()) {
          ++t.failed;
          std::printf("%s %d trials seed %d %s: failed: %s\n", name.c_str(), trials, seed, method.c_str(),
                      failure.c_str());
          if (csv)
            std::fprintf(csv, "%s,%d,%d,%s,,,,,0,0,0,0,0,0,0,%.3f,,\"%s\"\n", name.c_str(), trials, seed,
                         method.c_str(), seconds, failure.c_str());
          continue;
        }
        const Eigen::Matrix4d error = r.transform * truth.inverse();
        double addS = 0;
        int counted = 0;
        for (std::size_t i = 0; i < P.size(); i += 10, ++counted)
          addS += grid.distance((error * P.points[i].homogeneous()).head<3>());
        addS /= std::max(1, counted);
        const double functional =
            ((error * tool.functionalPoint.homogeneous()).head<3>() - tool.functionalPoint).norm();
        const bool in = within(r.transform, truth);
        const bool right = in || (addS < 0.005 && functional < 0.01);
        const bool along = right || alongReported(r.transform, truth, r.unconstrained);
        bool truthIn = r.hypotheses.empty() && in;
        for (const auto& h : r.hypotheses) truthIn = truthIn || within(h.transform, truth);
        t.within += in;
        t.addS += addS < 0.005;
        t.rightOrAlong += along;
        t.truthInHypotheses += truthIn;
        t.confidentWrong += (r.confident && !right);
        std::printf("%-10s %3d trials seed %2d %-21s rot %6.1f deg trans %6.1f mm ADD-S %5.1f mm fp %5.1f mm%s%s%s "
                    "hyp %zu unc %zu%s %.2f s\n",
                    name.c_str(), trials, seed, method.c_str(), rotationErrorDeg(r.transform, truth),
                    1000 * translationError(r.transform, truth), 1000 * addS, 1000 * functional,
                    in ? " within" : "", right && !in ? " right" : "", along && !right ? " along" : "",
                    r.hypotheses.size(), r.unconstrained.size(), r.confident ? " confident" : "", seconds);
        std::fflush(stdout);
        if (csv) {
          std::fprintf(csv, "%s,%d,%d,%s,%.3f,%.2f,%.2f,%.2f,%d,%d,%d,%d,%zu,%zu,%d,%.3f,%.3f,\n", name.c_str(),
                       trials, seed, method.c_str(), rotationErrorDeg(r.transform, truth),
                       1000 * translationError(r.transform, truth), 1000 * addS, 1000 * functional, in, right, along,
                       truthIn, r.hypotheses.size(), r.unconstrained.size(), r.confident, seconds, r.fieldSeconds);
          std::fflush(csv);
        }
      }
    }
  }
  if (csv) std::fclose(csv);

  std::printf("\n%d seeds per row (time: mean wall-clock seconds per registration, field build included; "
              "failed: the call threw)\n\n",
              seeds);
  std::printf("| tool | trials | method | within 5 deg / 1 cm | ADD-S < 5 mm | right or along reported | "
              "truth in hypotheses | confident wrong | time (s) | failed |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|\n");
  for (std::size_t row = 0; row < rows.size(); ++row)
    for (const auto& method : methods) {
      const Tally& t = tallies[{row, method}];
      std::printf("| %s | %d | %s | %d/%d | %d/%d | %d/%d | %d/%d | %d | %.2f | %d |\n", rows[row].first.c_str(),
                  rows[row].second, method.c_str(), t.within, t.sessions, t.addS, t.sessions, t.rightOrAlong,
                  t.sessions, t.truthInHypotheses, t.sessions, t.confidentWrong, t.seconds / t.sessions, t.failed);
    }
  return 0;
}
