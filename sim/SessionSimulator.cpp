#include "sim/SessionSimulator.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <limits>
#include <map>
#include <optional>
#include <sstream>

#include "model/Error.h"
#include "model/Mesh.h"
#include "model/Random.h"

namespace actuate {

namespace {

// The hand: three finger pads and the palm, in the manifest's (and the tactile columns') order.
constexpr int kF1 = 0, kF2 = 1, kF3 = 2, kPalm = 3;
constexpr int kArrayCount = 4;
const std::array<const char*, kArrayCount> kArrayNames{"f1", "f2", "f3", "palm"};

std::vector<TactileArrayLayout> handLayouts() {
  std::vector<TactileArrayLayout> layouts;
  for (int a = 0; a < kArrayCount; ++a) {
    TactileArrayLayout layout;
    layout.name = kArrayNames[static_cast<std::size_t>(a)];
    layout.rows = 4;
    layout.cols = 6;
    layout.pitchX = layout.pitchY = a == kPalm ? 0.009 : 0.0045;
    layouts.push_back(layout);
  }
  return layouts;
}

double smoothstep(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3.0 - 2.0 * x);
}

double radians(double degrees) { return degrees * M_PI / 180.0; }

// Rotation whose z axis is `inward` (into the surface) and whose x axis is `along` made
// perpendicular to it; y completes a right-handed frame.
Eigen::Matrix3d padFrame(const Eigen::Vector3d& inward, const Eigen::Vector3d& along) {
  const Eigen::Vector3d z = inward.normalized();
  Eigen::Vector3d x = along - along.dot(z) * z;
  if (x.norm() < 1e-9) x = z.unitOrthogonal();
  x.normalize();
  Eigen::Matrix3d r;
  r.col(0) = x;
  r.col(1) = z.cross(x);
  r.col(2) = z;
  return r;
}

Eigen::Vector3d closestPointOnMesh(const Mesh& mesh, const Eigen::Vector3d& p) {
  Eigen::Vector3d best = p;
  double bestDistance = std::numeric_limits<double>::infinity();
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d q =
        closestPointOnTriangle(p, mesh.vertices[static_cast<std::size_t>(t[0])],
                               mesh.vertices[static_cast<std::size_t>(t[1])],
                               mesh.vertices[static_cast<std::size_t>(t[2])]);
    const double d = (q - p).squaredNorm();
    if (d < bestDistance) {
      bestDistance = d;
      best = q;
    }
  }
  return best;
}

// One array in one trial, in the model frame.
struct ArrayPlan {
  bool touching = false;
  Eigen::Isometry3d contactPose = Eigen::Isometry3d::Identity();  // at the moment of touch
  Eigen::Vector3d contactPoint = Eigen::Vector3d::Zero();
  Eigen::Vector2d contactOffset = Eigen::Vector2d::Zero();  // (u, v): the contact in the array
  double amplitude = 0, gain = 1, rise = 0.05, release = 0.1, radius = 0.009;

  // Away from the object: the array backs off along its -z.
  Eigen::Vector3d back() const { return -contactPose.linear().col(2); }
};

struct Grasp {
  std::array<ArrayPlan, kArrayCount> arrays;
  std::optional<Eigen::Vector3d> innerLink;  // where f3's inner link rests on the tool, if it does
};

struct TrialPlan {
  Trial stages;
  double touchTime = 0, retractStart = 0, retractEnd = 0, transitEnd = 0;
  double approach = 0.04;
  double tremorHz = 8.0;
  Grasp grasp;
  bool actuated = false;
  double actuationTime = 0;
  // Forward-kinematics bias of this trial, robot frame: rotation (axis-angle) about `pivot`,
  // then translation; each finger adds its own offset.
  Eigen::Vector3d biasTranslation = Eigen::Vector3d::Zero();
  Eigen::Vector3d biasRotation = Eigen::Vector3d::Zero();
  Eigen::Vector3d pivot = Eigen::Vector3d::Zero();
  std::array<Eigen::Vector3d, kArrayCount> fingerBias{};
};

// Chooses where a trial touches the tool and how the hand's arrays sit there.
class GraspPlanner {
 public:
  GraspPlanner(const ToolModel& tool, const SimulatorParams& params,
               const std::vector<TactileArrayLayout>& layouts, std::uint64_t seed)
      : tool_(tool), params_(params), layouts_(layouts), squeeze_(tool.behavior == "squeeze") {
    const Eigen::AlignedBox3d box = tool.mesh.bounds();
    sweep_ = box.diagonal().norm() + 0.05;
    SamplingOptions sampling;
    sampling.count = static_cast<std::size_t>(std::max(1000, params.candidatePoints));
    sampling.seed = seed;
    const PointCloud cloud = sampleSurface(tool.mesh, sampling);
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      const double d = (cloud.points[i] - tool.exploreCentre).norm();
      if (d > tool.exploreRadius) continue;
      // Pressing comes from above: only places facing up qualify.
      if (!squeeze_ && cloud.normals[i].z() < 0.9) continue;
      candidates_.push_back({cloud.points[i], cloud.normals[i], d});
    }
    if (candidates_.empty())
      throw Error("tool '" + tool.name + "' has no " + (squeeze_ ? "" : "upward-facing ") +
                  "surface within " + std::to_string(tool.exploreRadius) +
                  " m of its explore centre");
    // Sorted by distance for the radius-uniform draw (stable: equal distances keep sample order).
    std::stable_sort(
        candidates_.begin(), candidates_.end(),
        [](const Candidate& a, const Candidate& b) { return a.distance < b.distance; });
  }

  Grasp plan(double approach, Random& rng) const {
    for (int attempt = 0; attempt < 2000; ++attempt) {
      const Candidate& c = pick(rng);
      std::optional<Grasp> grasp =
          squeeze_ ? trySqueeze(c, approach, rng) : tryPress(c, approach, rng);
      if (grasp) return *grasp;
    }
    throw Error("tool '" + tool_.name + "': found no place to " + tool_.behavior +
                " within its explore region (2000 tries)");
  }

 private:
  struct Candidate {
    Eigen::Vector3d point, normal;
    double distance;
  };

  const Candidate& pick(Random& rng) const {
    if (!squeeze_) return candidates_[rng.index(candidates_.size())];  // area-uniform
    // Squeeze: the distance to the explore centre is drawn uniformly, so that places near the
    // centre (the trigger, the switch) come up as often as places far from it, as when a robot
    // explores around a suspected trigger; area-uniform draws would rarely hit a part a
    // centimetre across.
    const double r = rng.uniform(0.0, tool_.exploreRadius);
    const double window = 0.002;
    auto lo = std::lower_bound(candidates_.begin(), candidates_.end(), r - window,
                               [](const Candidate& c, double d) { return c.distance < d; });
    auto hi = std::lower_bound(lo, candidates_.end(), r + window,
                               [](const Candidate& c, double d) { return c.distance < d; });
    if (lo == hi) {  // nothing at this distance: the nearest one
      if (lo == candidates_.end()) --lo;
      return *lo;
    }
    return *(lo + static_cast<std::ptrdiff_t>(rng.index(static_cast<std::uint64_t>(hi - lo))));
  }

  // How far the surface rises above the pad's plane over a footprint of half-extents (hx, hy)
  // around the pad's centre, less what a pad curved with `radius` (seen from the contact at
  // `offset`) leaves room for; the largest value over the footprint (negative: a gap). Looks
  // along the pad's axis from beyond the tool's bounds (sweep_ exceeds their diagonal), so the
  // whole approach path counts and the first hit is the outermost surface. -inf when the
  // footprint sees no surface at all.
  double protrusion(const Eigen::Isometry3d& pose, double hx, double hy,
                    const Eigen::Vector2d& offset, double radius) const {
    const Eigen::Vector3d out = -pose.linear().col(2);
    double worst = -std::numeric_limits<double>::infinity();
    for (int i = -2; i <= 2; ++i) {
      for (int j = -1; j <= 1; ++j) {
        const Eigen::Vector2d local(0.5 * i * hx, j * hy);
        const Eigen::Vector3d origin =
            pose * Eigen::Vector3d(local.x(), local.y(), 0.0) + sweep_ * out;
        const auto hits = intersectRay(tool_.mesh, origin, -out);
        if (hits.empty()) continue;
        const double room = radius > 0 ? (local - offset).squaredNorm() / (2.0 * radius) : 0.0;
        worst = std::max(worst, sweep_ - hits.front().distance - room);
      }
    }
    return worst;
  }

  // The pad and its approach pose stay above the table.
  bool aboveTable(const Eigen::Isometry3d& pose, const TactileArrayLayout& layout,
                  double approach) const {
    const double hx = 0.5 * layout.cols * layout.pitchX, hy = 0.5 * layout.rows * layout.pitchY;
    const Eigen::Vector3d out = -pose.linear().col(2);
    for (int i = -1; i <= 1; i += 2)
      for (int j = -1; j <= 1; j += 2)
        for (double d : {0.0, approach})
          if ((pose * Eigen::Vector3d(i * hx, j * hy, 0.0) + d * out).z() < params_.tableClearance)
            return false;
    return true;
  }

  Eigen::Vector2d randomOffset(const TactileArrayLayout& layout, Random& rng) const {
    const double f = params_.contactOffsetFraction;
    const double ex = 0.5 * (layout.cols - 1) * layout.pitchX,
                 ey = 0.5 * (layout.rows - 1) * layout.pitchY;
    return {rng.uniform(-f * ex, f * ex), rng.uniform(-f * ey, f * ey)};
  }

  // A touching pad at `point` with the outward `normal`, its x axis along `along`.
  bool placeTouching(ArrayPlan& plan, int array, const Eigen::Vector3d& point,
                     const Eigen::Vector3d& normal, const Eigen::Vector3d& along, double approach,
                     Random& rng) const {
    const TactileArrayLayout& layout = layouts_[static_cast<std::size_t>(array)];
    plan.touching = true;
    plan.contactPoint = point;
    plan.contactOffset = randomOffset(layout, rng);
    plan.contactPose.linear() = padFrame(-normal, along);
    plan.contactPose.translation() =
        point - plan.contactPose.linear() *
                    Eigen::Vector3d(plan.contactOffset.x(), plan.contactOffset.y(), 0);
    if (point.z() < params_.tableClearance) return false;
    if (!aboveTable(plan.contactPose, layout, approach)) return false;
    // The sensing cells must lie on the surface; the pad curves away from it towards its rim.
    const double hx = 0.5 * (layout.cols - 1) * layout.pitchX,
                 hy = 0.5 * (layout.rows - 1) * layout.pitchY;
    const double radius = array == kPalm ? params_.palmPadRadius : params_.fingerPadRadius;
    return protrusion(plan.contactPose, hx, hy, plan.contactOffset, radius) <= params_.padTolerance;
  }

  // A pad that must stay clear of the tool by a few millimetres.
  bool clear(const ArrayPlan& plan, int array, double approach) const {
    const TactileArrayLayout& layout = layouts_[static_cast<std::size_t>(array)];
    const double hx = 0.5 * layout.cols * layout.pitchX, hy = 0.5 * layout.rows * layout.pitchY;
    return aboveTable(plan.contactPose, layout, approach) &&
           protrusion(plan.contactPose, hx, hy, Eigen::Vector2d::Zero(), 0.0) <= -0.003;
  }

  // Farthest surface along -normal from the `point` side: where a finger coming from the other
  // side touches. Empty when the line misses, the surface there faces the wrong way, or the tool
  // is too thick or too thin.
  std::optional<RayHit> oppositeSide(const Eigen::Vector3d& point,
                                     const Eigen::Vector3d& normal) const {
    const double lead = 0.01;
    const auto hits = intersectRay(tool_.mesh, point + lead * normal, -normal);
    if (hits.empty()) return std::nullopt;
    RayHit far = hits.back();
    const double thickness = far.distance - lead;
    if (thickness < 0.003 || thickness > params_.maxThickness) return std::nullopt;
    if (far.normal.dot(normal) > -0.5) return std::nullopt;
    return far;
  }

  std::optional<Grasp> trySqueeze(const Candidate& c, double approach, Random& rng) const {
    const Eigen::Vector3d& p = c.point;
    const Eigen::Vector3d& n = c.normal;
    // The fingers' spread direction t is random in the tangent plane; the fingers lie along
    // b = n x t with the palm on the +b side, never below the grasp (the table is there).
    const Eigen::Vector3d e1 = n.unitOrthogonal(), e2 = n.cross(e1);
    const double angle = rng.uniform(0.0, 2.0 * M_PI);
    Eigen::Vector3d t = std::cos(angle) * e1 + std::sin(angle) * e2;
    Eigen::Vector3d b = n.cross(t);
    if (b.z() < 0) {
      t = -t;
      b = -b;
    }
    const auto far = oppositeSide(p, n);
    if (!far) return std::nullopt;

    Grasp grasp;
    auto& arrays = grasp.arrays;
    // Fingertips point away from the palm (-b).
    if (!placeTouching(arrays[kF3], kF3, p, n, -b, approach, rng)) return std::nullopt;
    const double half = 0.5 * params_.fingerSpread;
    for (int f : {kF1, kF2}) {
      const Eigen::Vector3d side = (f == kF1 ? half : -half) * t;
      const auto hits = intersectRay(tool_.mesh, p + side + 0.01 * n, -n);
      if (hits.empty()) return std::nullopt;
      const RayHit& q = hits.back();
      const double thickness = (p - q.point).dot(n);
      if (thickness < 0.003 || thickness > params_.maxThickness || q.normal.dot(n) > -0.5)
        return std::nullopt;
      if (!placeTouching(arrays[static_cast<std::size_t>(f)], f, q.point, q.normal, -b, approach,
                         rng))
        return std::nullopt;
    }

    // Palm: beyond the tool's extent along +b from the middle of the squeeze, facing it.
    const Eigen::Vector3d middle = 0.5 * (p + far->point);
    const auto towardsPalm = intersectRay(tool_.mesh, middle + sweep_ * b, -b);
    const double extent = towardsPalm.empty() ? 0.0 : sweep_ - towardsPalm.front().distance;
    const double gap = rng.uniform(params_.palmClearanceMin, params_.palmClearanceMax);
    ArrayPlan& palm = arrays[kPalm];
    palm.contactPose.linear() = padFrame(-b, t);
    palm.contactPose.translation() = middle + (extent + gap) * b;
    palm.contactPoint = palm.contactPose.translation();
    if (!clear(palm, kPalm, approach)) return std::nullopt;

    // f3's inner link (its proximal phalanx) lies between the contact and the palm; it rests on
    // the tool only where the surface runs on along the finger (not where it curves away).
    const Eigen::Vector3d link = p + params_.innerLinkDistance * b;
    const Eigen::Vector3d onSurface = closestPointOnMesh(tool_.mesh, link);
    if ((onSurface - link).norm() <= params_.innerLinkReach) grasp.innerLink = onSurface;
    return grasp;
  }

  std::optional<Grasp> tryPress(const Candidate& c, double approach, Random& rng) const {
    const Eigen::Vector3d& p = c.point;
    const Eigen::Vector3d& n = c.normal;
    // The palm comes down with its long side roughly along the tool's x axis (the stapler's arm).
    const Eigen::Vector3d along =
        Eigen::AngleAxisd(rng.uniform(-0.25, 0.25), n) * Eigen::Vector3d::UnitX();
    Grasp grasp;
    auto& arrays = grasp.arrays;
    if (!placeTouching(arrays[kPalm], kPalm, p, n, along, approach, rng)) return std::nullopt;
    // Fingers stretched out around the palm, 2 cm higher, not touching.
    const std::array<Eigen::Vector3d, 3> fingerOffsets{Eigen::Vector3d(0.045, 0.022, -0.02),
                                                       Eigen::Vector3d(0.045, -0.022, -0.02),
                                                       Eigen::Vector3d(-0.045, 0.0, -0.02)};
    for (int f : {kF1, kF2, kF3}) {
      ArrayPlan& finger = arrays[static_cast<std::size_t>(f)];
      finger.contactPose = arrays[kPalm].contactPose *
                           Eigen::Translation3d(fingerOffsets[static_cast<std::size_t>(f)]);
      finger.contactPoint = finger.contactPose.translation();
      if (!clear(finger, f, approach)) return std::nullopt;
    }
    return grasp;
  }

  const ToolModel& tool_;
  const SimulatorParams& params_;
  const std::vector<TactileArrayLayout>& layouts_;
  bool squeeze_;
  double sweep_ = 0.3;
  std::vector<Candidate> candidates_;
};

// Whether this grasp actuates the tool, by the tool's own rule.
bool decideActuation(const ToolModel& tool, const SimulatorParams& params, const Grasp& grasp,
                     Random& rng) {
  const Eigen::Vector3d& f3 = grasp.arrays[kF3].contactPoint;
  const Eigen::Vector3d& fp = tool.functionalPoint;
  if (tool.name == "drill") return (f3 - fp).norm() <= params.drillTriggerRadius;
  if (tool.name == "flashlight")
    return (f3 - fp).norm() <= params.flashlightSwitchRadius ||
           (grasp.innerLink && (*grasp.innerLink - fp).norm() <= params.flashlightSwitchRadius);
  if (tool.name == "stapler") {
    // The arm gives way more easily the nearer the palm is to its front end.
    const Eigen::Vector3d axis = fp - tool.exploreCentre;
    const double length = axis.norm();
    if (length <= 0) return false;
    const double s =
        (grasp.arrays[kPalm].contactPoint - tool.exploreCentre).dot(axis) / (length * length);
    const double chance =
        1.0 / (1.0 + std::exp(-(s - params.staplerMidpoint) / params.staplerWidth));
    return rng.chance(chance);
  }
  const int actuating = tool.behavior == "press" ? kPalm : kF3;
  return (grasp.arrays[static_cast<std::size_t>(actuating)].contactPoint - fp).norm() <=
         tool.functionalRadius;
}

ToolSound toolSoundOf(const ToolModel& tool) {
  if (tool.name == "drill") return ToolSound::DrillMotor;
  if (tool.name == "stapler" || tool.behavior == "press") return ToolSound::StapleCrunch;
  return ToolSound::SwitchClick;
}

void validate(const ToolModel& tool, const SimulatorParams& p) {
  auto require = [](bool ok, const std::string& what) {
    if (!ok) throw Error("simulator: " + what);
  };
  for (std::size_t j = 0; j < p.probes.size(); ++j) {
    const ProbeTouch& probe = p.probes[j];
    const std::string which = "probe " + std::to_string(j) + ": ";
    require(std::find(kArrayNames.begin(), kArrayNames.end(), probe.array) != kArrayNames.end(),
            which + "unknown array '" + probe.array + "' (known: f1, f2, f3, palm)");
    require(probe.point.allFinite(), which + "point is not three finite numbers");
    require(probe.approach.allFinite() && probe.approach.norm() > 1e-9,
            which + "approach is not a finite non-zero vector");
  }
  require(tool.behavior == "squeeze" || tool.behavior == "press",
          "tool '" + tool.name + "' has behavior '" + tool.behavior + "' (squeeze or press)");
  require(!tool.mesh.empty(), "tool '" + tool.name + "' has an empty mesh");
  require(p.trials >= 1, "trials must be at least 1");
  require(p.audioRate > 0 && p.tactileRate > 0 && p.poseRate > 0, "rates must be positive");
  // The tools' band noise is centred up to 2.5 kHz with whines around it: below 8 kHz those
  // filters sit above Nyquist, turn unstable and fill the recording with non-finite samples.
  require(p.audioRate >= 8000, "the audio rate must be at least 8000 Hz (the tools' sounds reach 4 kHz)");
  require(p.tactileTimeJitter >= 0 && p.tactileTimeJitter < 0.5,
          "tactileTimeJitter must be in [0, 0.5) so that times keep increasing");
  auto range = [&](double lo, double hi, const char* name) {
    require(lo <= hi, std::string(name) + ": minimum above maximum");
  };
  range(p.objectDistanceMin, p.objectDistanceMax, "objectDistance");
  range(p.localizeMin, p.localizeMax, "localize");
  range(p.touchFractionMin, p.touchFractionMax, "touchFraction");
  range(p.actuateMin, p.actuateMax, "actuate");
  range(p.retractMin, p.retractMax, "retract");
  range(p.transitMin, p.transitMax, "transit");
  range(p.restMin, p.restMax, "rest");
  range(p.approachMin, p.approachMax, "approach");
  range(p.cellOffsetMin, p.cellOffsetMax, "cellOffset");
  range(p.contactAmplitudeMin, p.contactAmplitudeMax, "contactAmplitude");
  range(p.actuationGainMin, p.actuationGainMax, "actuationGain");
  range(p.contactRiseMin, p.contactRiseMax, "contactRise");
  range(p.releaseMin, p.releaseMax, "release");
  range(p.spuriousAmplitudeMin, p.spuriousAmplitudeMax, "spuriousAmplitude");
  range(p.toolOnsetMin, p.toolOnsetMax, "toolOnset");
  range(p.motorWhineMinHz, p.motorWhineMaxHz, "motorWhine");
  require(p.localizeMin > 0 && p.actuateMin > 0 && p.retractMin > 0,
          "stage durations must be positive");
  require(p.contactRiseMin > 0 && p.releaseMin > 0 && p.actuationRamp > 0,
          "pressure ramps must be positive");
  require(p.touchFractionMin > 0 && p.touchFractionMax < 1, "touchFraction must lie in (0, 1)");
  require(p.releaseMax < p.retractMin, "release must end before the retraction does");
  require(p.toolOnsetMax < p.actuateMin, "the tool's sound must start inside the actuation stage");
  require(p.driftPeriodMin > 0 && p.driftPeriodMax >= p.driftPeriodMin, "drift periods");
  require(p.spuriousCellsMax >= 1 && p.spuriousSamplesMax >= 1, "spurious sizes must be >= 1");
  require(p.fkBiasCorrelation >= 0 && p.fkBiasCorrelation < 1,
          "fkBiasCorrelation must be in [0, 1)");
}

Eigen::Vector3d gaussianVector(Random& rng, double sigma) {
  return {rng.normal(0, sigma), rng.normal(0, sigma), rng.normal(0, sigma)};
}

// Pressure on a touching array at time t (raw units); `ramp`: rise time to the actuation level.
double pressure(const TrialPlan& trial, const ArrayPlan& a, double t, double ramp) {
  const Trial& s = trial.stages;
  if (!a.touching || t < trial.touchTime) return 0.0;
  if (t < s.actuateStart) return a.amplitude * smoothstep((t - trial.touchTime) / a.rise);
  if (t < s.actuateEnd) {
    const double level = smoothstep((t - s.actuateStart) / ramp);
    const double tremor =
        1.0 + 0.03 * level * std::sin(2.0 * M_PI * trial.tremorHz * (t - s.actuateStart));
    return a.amplitude * (1.0 + (a.gain - 1.0) * level) * tremor;
  }
  if (t < s.actuateEnd + a.release)
    return a.amplitude * a.gain * (1.0 - smoothstep((t - s.actuateEnd) / a.release));
  return 0.0;
}

// Finds the trial whose time segment holds t: segment i runs until trial i's transit ends.
class SegmentCursor {
 public:
  explicit SegmentCursor(const std::vector<TrialPlan>& trials) : trials_(trials) {}
  std::size_t at(double t) {  // t must not decrease between calls
    while (index_ + 1 < trials_.size() && t >= trials_[index_].transitEnd) ++index_;
    return index_;
  }

 private:
  const std::vector<TrialPlan>& trials_;
  std::size_t index_ = 0;
};

class Simulation {
 public:
  Simulation(const ToolModel& tool, const SimulatorParams& params,
             const std::function<void(double)>& progress)
      : tool_(tool), params_(params), progress_(progress), layouts_(handLayouts()) {}

  Session run() {
    validate(tool_, params_);
    Random master(params_.seed);
    const std::uint64_t placementSeed = master.next(), candidateSeed = master.next(),
                        trialSeed = master.next(), poseSeed = master.next(),
                        tactileSeed = master.next(), audioSeed = master.next();
    // Streams added later draw after these, so that the ones above stay what they were; probes
    // draw only from their own, so that a session extended by probes keeps its earlier part.
    const std::uint64_t spuriousSeed = master.next(), probeSeed = master.next(),
                        probeAudioSeed = master.next();
    place(placementSeed);
    planTrials(candidateSeed, trialSeed);
    planProbes(probeSeed);
    report(0.1);

    Session session;
    session.object = tool_.name;
    session.behavior = tool_.behavior;
    std::ostringstream notes;
    notes << "simulated by Actuate's SessionSimulator: " << params_.trials << " trials, seed "
          << params_.seed;
    if (!params_.probes.empty()) notes << ", " << params_.probes.size() << " probe trials";
    session.notes = notes.str();
    session.files.model = tool_.name + ".ply";
    session.arrays = layouts_;
    if (tool_.behavior == "squeeze") {
      session.localizationArrays = {"f1", "f2", "f3", "palm"};
      session.actuationArray = "f3";
    } else {
      session.localizationArrays = {"palm"};
      session.actuationArray = "palm";
    }
    for (const auto& trial : trials_) session.trials.push_back(trial.stages);
    session.groundTruth = groundTruth();

    session.audio.sampleRate = params_.audioRate;
    session.audio.channel = 0;
    session.audio.channelCount = 1;
    session.audio.encoding = "pcm16";
    session.audio.samples = audio(audioSeed, probeAudioSeed);  // sets the duration: everything else fits in it
    const double duration = session.audio.duration();
    session.poses = poses(poseSeed, duration);
    report(0.9);
    session.tactile = tactile(tactileSeed, spuriousSeed, duration);
    report(1.0);
    return session;
  }

 private:
  void report(double f) const {
    if (progress_) progress_(f);
  }

  void place(std::uint64_t seed) {
    Random rng(seed);
    const double yaw = rng.uniform(-M_PI, M_PI);
    const double limit = 2.0 * radians(params_.objectTiltDeg);
    const double roll = std::clamp(rng.normal(0, radians(params_.objectTiltDeg)), -limit, limit);
    const double pitch = std::clamp(rng.normal(0, radians(params_.objectTiltDeg)), -limit, limit);
    robotFromModel_ = Eigen::Isometry3d::Identity();
    robotFromModel_.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                                Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                                Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
                                   .toRotationMatrix();
    const double x = rng.uniform(params_.objectDistanceMin, params_.objectDistanceMax);
    const double y = rng.uniform(-params_.objectLateral, params_.objectLateral);
    robotFromModel_.translation() = Eigen::Vector3d(x, y, params_.tableHeight);
  }

  // A trial's stage times from `t` on (localization with its touch, then actuation).
  void drawStages(TrialPlan& trial, int index, double t, Random& rng) const {
    Trial& s = trial.stages;
    s.index = index;
    s.localizeStart = t;
    const double localize = rng.uniform(params_.localizeMin, params_.localizeMax);
    trial.touchTime = t + localize * rng.uniform(params_.touchFractionMin, params_.touchFractionMax);
    s.localizeEnd = t + localize;
    s.actuateStart =
        s.localizeEnd +
        (rng.chance(params_.stageGapChance) ? rng.uniform(0.0, params_.stageGapMax) : 0.0);
    s.actuateEnd = s.actuateStart + rng.uniform(params_.actuateMin, params_.actuateMax);
  }

  // Each array's pressure profile for a trial; returns the longest release of a touching array.
  double drawPressures(TrialPlan& trial, Random& rng) const {
    double longestRelease = 0;
    for (int a = 0; a < kArrayCount; ++a) {
      ArrayPlan& ap = trial.grasp.arrays[static_cast<std::size_t>(a)];
      ap.amplitude = rng.uniform(params_.contactAmplitudeMin, params_.contactAmplitudeMax);
      ap.gain = rng.uniform(params_.actuationGainMin, params_.actuationGainMax);
      ap.rise = rng.uniform(params_.contactRiseMin, params_.contactRiseMax);
      ap.release = rng.uniform(params_.releaseMin, params_.releaseMax);
      ap.radius = a == kPalm ? params_.palmContactRadius : params_.fingerContactRadius;
      if (ap.touching) longestRelease = std::max(longestRelease, ap.release);
    }
    return longestRelease;
  }

  // The trial's forward-kinematics bias, AR(1) from the trial before (drawn afresh for the
  // first) so that it drifts slowly, its pivot and each finger's own offset; then the trial
  // joins the plan.
  void addWithBias(TrialPlan& trial, Random& rng) {
    const double rho = params_.fkBiasCorrelation, innovation = std::sqrt(1.0 - rho * rho);
    const double positionSigma = params_.fkPositionSigma;
    const double rotationSigma = radians(params_.fkRotationSigmaDeg);
    if (trials_.empty()) {
      trial.biasTranslation = gaussianVector(rng, positionSigma);
      trial.biasRotation = gaussianVector(rng, rotationSigma);
    } else {
      const TrialPlan& previous = trials_.back();
      trial.biasTranslation =
          rho * previous.biasTranslation + innovation * gaussianVector(rng, positionSigma);
      trial.biasRotation =
          rho * previous.biasRotation + innovation * gaussianVector(rng, rotationSigma);
    }
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    for (const auto& ap : trial.grasp.arrays) centre += ap.contactPose.translation();
    trial.pivot = robotFromModel_ * (centre / kArrayCount);
    for (int a = 0; a < kArrayCount; ++a)
      trial.fingerBias[static_cast<std::size_t>(a)] =
          a == kPalm ? Eigen::Vector3d::Zero() : gaussianVector(rng, params_.fkFingerSigma);
    trials_.push_back(trial);
  }

  void planTrials(std::uint64_t candidateSeed, std::uint64_t seed) {
    const GraspPlanner planner(tool_, params_, layouts_, candidateSeed);
    Random rng(seed);
    double t = params_.startQuiet;
    for (int i = 0; i < params_.trials; ++i) {
      TrialPlan trial;
      Trial& s = trial.stages;
      drawStages(trial, i, t, rng);
      trial.approach = rng.uniform(params_.approachMin, params_.approachMax);
      trial.tremorHz = rng.uniform(6.0, 10.0);

      trial.grasp = planner.plan(trial.approach, rng);
      const double longestRelease = drawPressures(trial, rng);
      trial.actuated = decideActuation(tool_, params_, trial.grasp, rng);
      trial.actuationTime =
          s.actuateStart + rng.uniform(params_.toolOnsetMin, params_.toolOnsetMax);

      // The pads leave the surface once the pressure is gone, then the hand backs off.
      trial.retractStart = s.actuateEnd + longestRelease;
      trial.retractEnd = s.actuateEnd + rng.uniform(params_.retractMin, params_.retractMax);
      const bool last = i + 1 == params_.trials;
      trial.transitEnd =
          last ? trial.retractEnd
               : trial.retractEnd + rng.uniform(params_.transitMin, params_.transitMax);
      t = trial.transitEnd + rng.uniform(params_.restMin, params_.restMax);

      addWithBias(trial, rng);
    }
    recordingEnd_ = trials_.back().retractEnd + params_.endQuiet;
    baseRecordingEnd_ = recordingEnd_;
  }

  // The probe trials (SimulatorParams::probes), after the random ones: the named array comes
  // along the probe's line from a standoff and touches the first surface the true object
  // presents on it within kProbeReach past the probe's point; else it goes kProbeOvershoot past
  // the point and back, touching nothing. The other arrays trail behind it, out of the way.
  void planProbes(std::uint64_t seed) {
    if (params_.probes.empty()) return;
    constexpr double kProbeReach = 0.05, kProbeOvershoot = 0.03, kTrailBehind = 0.06;
    Random rng(seed);
    const Eigen::Isometry3d modelFromRobot = robotFromModel_.inverse();
    const Eigen::Vector3d upInModel = modelFromRobot.linear() * Eigen::Vector3d::UnitZ();
    // The last random trial now moves on to the first probe.
    TrialPlan& lastRandom = trials_.back();
    lastRandom.transitEnd = lastRandom.retractEnd + rng.uniform(params_.transitMin, params_.transitMax);
    double t = lastRandom.transitEnd + rng.uniform(params_.restMin, params_.restMax);
    const int actuating = tool_.behavior == "press" ? kPalm : kF3;
    for (std::size_t j = 0; j < params_.probes.size(); ++j) {
      const ProbeTouch& probe = params_.probes[j];
      const int array = static_cast<int>(
          std::find(kArrayNames.begin(), kArrayNames.end(), probe.array) - kArrayNames.begin());
      TrialPlan trial;
      Trial& s = trial.stages;
      drawStages(trial, params_.trials + static_cast<int>(j), t, rng);
      const double standoff = rng.uniform(params_.approachMin, params_.approachMax);
      trial.tremorHz = rng.uniform(6.0, 10.0);

      // The line in the model frame, from the standoff.
      const Eigen::Vector3d direction = (modelFromRobot.linear() * probe.approach).normalized();
      const Eigen::Vector3d target = modelFromRobot * probe.point;
      const Eigen::Vector3d start = target - standoff * direction;
      const auto hits = intersectRay(tool_.mesh, start, direction);
      ArrayPlan& ap = trial.grasp.arrays[static_cast<std::size_t>(array)];
      ap.contactPose.linear() = padFrame(direction, upInModel);
      ap.contactOffset = Eigen::Vector2d::Zero();
      if (!hits.empty() && hits.front().distance <= standoff + kProbeReach) {
        ap.touching = true;
        ap.contactPoint = hits.front().point;
        trial.approach = hits.front().distance;
      } else {
        ap.contactPoint = target + kProbeOvershoot * direction;
        trial.approach = standoff + kProbeOvershoot;
      }
      ap.contactPose.translation() = ap.contactPoint;
      // The others: behind the probing array along the line, and to its sides.
      const std::array<Eigen::Vector3d, 3> trail{Eigen::Vector3d(0.04, 0.0, -kTrailBehind),
                                                 Eigen::Vector3d(-0.04, 0.0, -kTrailBehind),
                                                 Eigen::Vector3d(0.0, 0.04, -kTrailBehind)};
      std::size_t next = 0;
      for (int a = 0; a < kArrayCount; ++a) {
        if (a == array) continue;
        ArrayPlan& other = trial.grasp.arrays[static_cast<std::size_t>(a)];
        other.contactPose = ap.contactPose * Eigen::Translation3d(trail[next++]);
        other.contactPoint = other.contactPose.translation();
      }

      const double longestRelease = drawPressures(trial, rng);
      // The tool's own rule, for the actuation array's true contact: only when it touches.
      const bool rule = decideActuation(tool_, params_, trial.grasp, rng);
      trial.actuated = trial.grasp.arrays[static_cast<std::size_t>(actuating)].touching && rule;
      trial.actuationTime =
          s.actuateStart + rng.uniform(params_.toolOnsetMin, params_.toolOnsetMax);

      trial.retractStart = s.actuateEnd + longestRelease;
      trial.retractEnd = s.actuateEnd + rng.uniform(params_.retractMin, params_.retractMax);
      const bool last = j + 1 == params_.probes.size();
      const double transit = rng.uniform(params_.transitMin, params_.transitMax);
      trial.transitEnd = last ? trial.retractEnd : trial.retractEnd + transit;
      t = trial.transitEnd + rng.uniform(params_.restMin, params_.restMax);

      addWithBias(trial, rng);
    }
    recordingEnd_ = trials_.back().retractEnd + params_.endQuiet;
  }

  GroundTruth groundTruth() const {
    GroundTruth truth;
    truth.modelFromRobot = robotFromModel_.inverse().matrix();
    truth.functionalPoint = tool_.functionalPoint;
    truth.functionalRadius = tool_.functionalRadius;
    for (const auto& trial : trials_) {
      GroundTruthTrial g;
      g.trial = trial.stages.index;
      g.actuated = trial.actuated;
      for (int a = 0; a < kArrayCount; ++a) {
        const ArrayPlan& ap = trial.grasp.arrays[static_cast<std::size_t>(a)];
        if (!ap.touching) continue;
        g.touched.push_back(kArrayNames[static_cast<std::size_t>(a)]);
        g.contacts[kArrayNames[static_cast<std::size_t>(a)]] = ap.contactPoint;
      }
      if (trial.actuated) g.actuationTime = trial.actuationTime;
      g.touchTime = trial.touchTime;
      truth.trials.push_back(g);
    }
    return truth;
  }

  Eigen::Isometry3d approachPose(const TrialPlan& trial, int array) const {
    const ArrayPlan& ap = trial.grasp.arrays[static_cast<std::size_t>(array)];
    return Eigen::Translation3d(trial.approach * ap.back()) * ap.contactPose;
  }

  // The array's true pose in the model frame at time t within trial i's segment.
  Eigen::Isometry3d truePose(std::size_t i, int array, double t) const {
    const TrialPlan& trial = trials_[i];
    const ArrayPlan& ap = trial.grasp.arrays[static_cast<std::size_t>(array)];
    const Trial& s = trial.stages;
    const Eigen::Vector3d back = ap.back();
    double offset;  // along `back`, from the contact pose
    if (t < s.localizeStart) {
      offset = trial.approach;
    } else if (t < trial.touchTime) {
      offset = trial.approach *
               (1.0 - smoothstep((t - s.localizeStart) / (trial.touchTime - s.localizeStart)));
    } else if (t < trial.retractStart) {
      // Pressed in by the pads' compliance, in proportion to the pressure.
      const double peak = ap.amplitude * ap.gain;
      offset = ap.touching
                   ? -params_.squeezeTravel * pressure(trial, ap, t, params_.actuationRamp) / peak
                   : 0.0;
    } else if (t < trial.retractEnd) {
      offset = trial.approach *
               smoothstep((t - trial.retractStart) / (trial.retractEnd - trial.retractStart));
    } else if (i + 1 < trials_.size() && t < trial.transitEnd) {
      // The arm carries the hand to the next approach pose, lifting it over the tool.
      const double u = smoothstep((t - trial.retractEnd) / (trial.transitEnd - trial.retractEnd));
      const Eigen::Isometry3d from = approachPose(trial, array),
                              to = approachPose(trials_[i + 1], array);
      Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
      pose.linear() = Eigen::Quaterniond(from.linear())
                          .slerp(u, Eigen::Quaterniond(to.linear()))
                          .toRotationMatrix();
      pose.translation() = (1.0 - u) * from.translation() + u * to.translation() +
                           params_.transitLift * std::sin(M_PI * u) * Eigen::Vector3d::UnitZ();
      return pose;
    } else if (i + 1 < trials_.size()) {
      return approachPose(trials_[i + 1], array);
    } else {
      offset = trial.approach;
    }
    return Eigen::Translation3d(offset * back) * ap.contactPose;
  }

  // Whether the hand moves at t (the pads vibrate a little then).
  bool moving(std::size_t i, double t) const {
    const TrialPlan& trial = trials_[i];
    return (t > trial.stages.localizeStart && t < trial.touchTime) ||
           (t > trial.retractStart && t < trial.transitEnd);
  }

  std::map<std::string, PoseTrack> poses(std::uint64_t seed, double duration) const {
    Random rng(seed);
    std::map<std::string, PoseTrack> tracks;
    const std::size_t count = static_cast<std::size_t>(std::floor(duration * params_.poseRate)) + 1;
    std::array<PoseTrack, kArrayCount> built;
    std::array<Eigen::Quaterniond, kArrayCount> previous;
    for (auto& q : previous) q = Eigen::Quaterniond::Identity();
    for (auto& track : built) track.reserve(count);
    SegmentCursor cursor(trials_);
    const double jitterRotation = radians(params_.fkJitterRotationDeg);
    for (std::size_t k = 0; k < count; ++k) {
      const double t = static_cast<double>(k) / params_.poseRate;
      if (t > duration) break;
      const std::size_t i = cursor.at(t);
      const TrialPlan& trial = trials_[i];
      // The bias changes while the arm moves to the next trial.
      double u = 0;
      if (i + 1 < trials_.size() && t > trial.retractEnd)
        u = smoothstep((t - trial.retractEnd) / (trial.transitEnd - trial.retractEnd));
      const TrialPlan& next = i + 1 < trials_.size() ? trials_[i + 1] : trial;
      const Eigen::Vector3d biasT = (1 - u) * trial.biasTranslation + u * next.biasTranslation;
      const Eigen::Vector3d biasR = (1 - u) * trial.biasRotation + u * next.biasRotation;
      const Eigen::Vector3d pivot = (1 - u) * trial.pivot + u * next.pivot;
      const Eigen::Matrix3d errorRotation =
          Eigen::AngleAxisd(biasR.norm(), biasR.norm() > 0 ? Eigen::Vector3d(biasR.normalized())
                                                           : Eigen::Vector3d::UnitZ())
              .toRotationMatrix();
      for (int a = 0; a < kArrayCount; ++a) {
        const std::size_t ai = static_cast<std::size_t>(a);
        const Eigen::Isometry3d truth = robotFromModel_ * truePose(i, a, t);
        const Eigen::Vector3d finger = (1 - u) * trial.fingerBias[ai] + u * next.fingerBias[ai];
        const Eigen::Vector3d jitter = gaussianVector(rng, params_.fkJitterSigma);
        const Eigen::Vector3d jitterAngles = gaussianVector(rng, jitterRotation);
        Pose pose;
        pose.position =
            errorRotation * (truth.translation() - pivot) + pivot + biasT + finger + jitter;
        const Eigen::Matrix3d jitterR =
            Eigen::AngleAxisd(jitterAngles.norm(), jitterAngles.norm() > 0
                                                       ? Eigen::Vector3d(jitterAngles.normalized())
                                                       : Eigen::Vector3d::UnitZ())
                .toRotationMatrix();
        Eigen::Quaterniond q(jitterR * errorRotation * truth.linear());
        q.normalize();
        if (q.dot(previous[ai]) < 0) q.coeffs() = -q.coeffs();  // keep the sign continuous
        previous[ai] = q;
        pose.rotation = q;
        built[ai].append(t, pose);
      }
    }
    for (int a = 0; a < kArrayCount; ++a)
      tracks[kArrayNames[static_cast<std::size_t>(a)]] =
          std::move(built[static_cast<std::size_t>(a)]);
    return tracks;
  }

  TactileData tactile(std::uint64_t seed, std::uint64_t spuriousSeed, double duration) const {
    Random rng(seed);
    const int cellsPerArray = layouts_.front().cellCount();
    const int total = kArrayCount * cellsPerArray;
    const double period = 1.0 / params_.tactileRate;
    // Per-cell constants: zero-load offset, noise level, and a slow sinusoidal drift, kept as a
    // phasor turned by one sample period per sample (the drift's periods are minutes, so the
    // timestamps' jitter does not matter to it, and this saves a sine per reading).
    std::vector<double> offset(static_cast<std::size_t>(total)), noise(offset.size());
    std::vector<std::complex<double>> drift(offset.size()), driftStep(offset.size());
    for (std::size_t c = 0; c < offset.size(); ++c) {
      offset[c] = rng.uniform(params_.cellOffsetMin, params_.cellOffsetMax);
      noise[c] = params_.tactileNoise * rng.uniform(0.8, 1.2);
      const double amplitude = params_.driftAmplitude * rng.uniform(0.3, 1.0);
      const double rate = 2.0 * M_PI / rng.uniform(params_.driftPeriodMin, params_.driftPeriodMax);
      drift[c] = std::polar(amplitude, rng.uniform(0.0, 2.0 * M_PI));
      driftStep[c] = std::polar(1.0, rate * period);
    }

    TactileData data;
    data.totalCells = total;
    const std::size_t count = static_cast<std::size_t>(std::floor(duration * params_.tactileRate));
    data.times.reserve(count);
    data.values.reserve(count * static_cast<std::size_t>(total));
    // The recording without the probe trials: its samples and its flicker stay as they are
    // without probes (the flicker is drawn after their noise, from the state the stream has then).
    const std::size_t baseAudioSamples =
        static_cast<std::size_t>(std::ceil(baseRecordingEnd_ * params_.audioRate));
    const double baseDuration =
        std::min(duration, static_cast<double>(baseAudioSamples) / params_.audioRate);
    const std::size_t baseCount = std::min(
        count, static_cast<std::size_t>(std::floor(baseDuration * params_.tactileRate)));
    std::optional<Random> flicker;
    // From the last random trial's retraction on, the hand moves on to the probes where it would
    // rest without them: that vibration draws from a stream of its own, so that `rng` gives the
    // same numbers as without probes up to baseCount.
    Random seeds(spuriousSeed);
    Random probeMotion(seeds.next());
    const double lastRandomRetractEnd =
        trials_[static_cast<std::size_t>(params_.trials) - 1].retractEnd;
    SegmentCursor cursor(trials_);
    for (std::size_t k = 0; k < count; ++k) {
      if (k == baseCount) flicker = rng;
      // The sensor's clock jitters a little around its nominal period; never backwards.
      const double t = k == 0 ? 0.0
                              : static_cast<double>(k) * period +
                                    params_.tactileTimeJitter * period * rng.uniform(-1.0, 1.0);
      data.times.push_back(t);
      const std::size_t i = cursor.at(t);
      const TrialPlan& trial = trials_[i];
      const bool shaking = moving(i, t);
      for (int a = 0; a < kArrayCount; ++a) {
        const TactileArrayLayout& layout = layouts_[static_cast<std::size_t>(a)];
        const ArrayPlan& ap = trial.grasp.arrays[static_cast<std::size_t>(a)];
        const double p = pressure(trial, ap, t, params_.actuationRamp);
        // The patch grows with the load like a Hertzian contact (radius ~ force^(1/3)).
        const double radius =
            p > 0 ? ap.radius * std::clamp(std::cbrt(p / ap.amplitude), 0.3, 1.3) : 0.0;
        for (int cell = 0; cell < cellsPerArray; ++cell) {
          const std::size_t c = static_cast<std::size_t>(a * cellsPerArray + cell);
          double v = offset[c] + drift[c].imag() + rng.normal(0.0, noise[c]);
          drift[c] *= driftStep[c];
          if (shaking)
            v += (t >= lastRandomRetractEnd ? probeMotion : rng).normal(0.0, params_.motionNoise);
          if (p > 0) {
            const Eigen::Vector3d centre = layout.cellCentre(cell);
            const double d2 =
                (centre.head<2>() - ap.contactOffset).squaredNorm() / (radius * radius);
            if (d2 < 1.0) v += p * (1.0 - d2) * (1.0 - d2);  // smooth, compact profile
          }
          data.values.push_back(static_cast<float>(v));
        }
      }
    }
    if (!flicker) flicker = rng;
    // Flicker after the random trials' recording (the probes' part) draws from streams of its
    // own, one per array, so that more probes keep the earlier probes' flicker too.
    addSpurious(data, *flicker, 0.0, baseDuration, baseCount, cellsPerArray);
    if (duration > baseDuration) {
      for (int a = 0; a < kArrayCount; ++a) {
        Random arrayRng(seeds.next());
        addSpurious(data, arrayRng, baseDuration, duration, data.times.size(), cellsPerArray, a);
      }
    }
    return data;
  }

  // A few cells that flicker for a sample or three: cable noise, a brushed wire.
  // Over [from, duration), on the samples before `end`; all arrays, or only `onlyArray`.
  void addSpurious(TactileData& data, Random& rng, double from, double duration, std::size_t end,
                   int cellsPerArray, int onlyArray = -1) const {
    if (params_.spuriousRate <= 0 || data.times.empty()) return;
    for (int a = 0; a < kArrayCount; ++a) {
      if (onlyArray >= 0 && a != onlyArray) continue;
      const TactileArrayLayout& layout = layouts_[static_cast<std::size_t>(a)];
      double t = from + -std::log(1.0 - rng.uniform()) / params_.spuriousRate;
      while (t < duration) {
        const std::size_t start = static_cast<std::size_t>(t * params_.tactileRate);
        const int length =
            1 + static_cast<int>(rng.index(static_cast<std::uint64_t>(params_.spuriousSamplesMax)));
        const int cells =
            1 + static_cast<int>(rng.index(static_cast<std::uint64_t>(params_.spuriousCellsMax)));
        const double amplitude =
            rng.uniform(params_.spuriousAmplitudeMin, params_.spuriousAmplitudeMax);
        int r = static_cast<int>(rng.index(static_cast<std::uint64_t>(layout.rows)));
        int c = static_cast<int>(rng.index(static_cast<std::uint64_t>(layout.cols)));
        for (int n = 0; n < cells; ++n) {
          const int column = a * cellsPerArray + r * layout.cols + c;
          for (int s = 0; s < length; ++s) {
            const std::size_t k = start + static_cast<std::size_t>(s);
            if (k >= end) break;
            data.values[k * static_cast<std::size_t>(data.totalCells) +
                        static_cast<std::size_t>(column)] +=
                static_cast<float>(amplitude * rng.uniform(0.6, 1.0));
          }
          // The next cell is a neighbour (one step along the row or the column).
          if (rng.chance(0.5))
            c = c + 1 < layout.cols ? c + 1 : c - 1;
          else
            r = r + 1 < layout.rows ? r + 1 : r - 1;
        }
        t += -std::log(1.0 - rng.uniform()) / params_.spuriousRate;
      }
    }
  }

  std::vector<float> audio(std::uint64_t seed, std::uint64_t probeSeed) const {
    Random rng(seed);
    // Everything after the last random trial's retraction (its transit to the first probe, the
    // probes' own sounds) draws from the probes' stream: the earlier draws stay as they were.
    Random probeRng(probeSeed);
    // The arm's moves from the last random trial on: a stream of their own, so that a probe
    // trial's draws do not depend on whether another probe follows it.
    Random probeMoves(probeRng.next());
    const std::size_t randomTrials = static_cast<std::size_t>(params_.trials);
    AudioSynthParams audioParams = params_.audio;
    audioParams.sampleRate = params_.audioRate;
    AudioScene scene;
    scene.duration = recordingEnd_;
    scene.toolSound = toolSoundOf(tool_);
    scene.backgroundSeed = rng.next();
    for (std::size_t i = 0; i < trials_.size(); ++i) {
      const TrialPlan& trial = trials_[i];
      Random& r = i < randomTrials ? rng : probeRng;
      MotorRun run;
      run.start = trial.stages.localizeStart;
      run.end = trial.retractEnd;
      run.whineHz = r.uniform(params_.motorWhineMinHz, params_.motorWhineMaxHz);
      run.noiseHz = r.uniform(2000.0, 3500.0);
      run.seed = r.next();
      scene.motorRuns.push_back(run);
      if (trial.transitEnd > trial.retractEnd)
        scene.armMoves.push_back(
            {trial.retractEnd, trial.transitEnd, (i + 1 < randomTrials ? rng : probeMoves).next()});
      if (trial.actuated) {
        ToolSoundEvent event;
        event.start = trial.actuationTime;
        event.gainDb = r.uniform(-params_.loudnessRangeDb, params_.loudnessRangeDb);
        event.seed = r.next();
        scene.toolEvents.push_back(event);
      }
    }
    return AudioSynth(audioParams).render(scene, [&](double f) { report(0.1 + 0.6 * f); });
  }

  const ToolModel& tool_;
  const SimulatorParams& params_;
  const std::function<void(double)>& progress_;
  const std::vector<TactileArrayLayout> layouts_;
  Eigen::Isometry3d robotFromModel_ = Eigen::Isometry3d::Identity();
  std::vector<TrialPlan> trials_;
  double recordingEnd_ = 0;
  double baseRecordingEnd_ = 0;  // without the probe trials
};

}  // namespace

Session SessionSimulator::run(const ToolModel& tool,
                              const std::function<void(double)>& progress) const {
  return Simulation(tool, params_, progress).run();
}

Session simulateSession(const ToolModel& tool, const SimulatorParams& params,
                        const std::function<void(double)>& progress) {
  return SessionSimulator(params).run(tool, progress);
}

}  // namespace actuate
