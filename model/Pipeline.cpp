#include "Pipeline.h"

#include <cmath>
#include <string>

#include "Error.h"

namespace actuate {

PointCloud combinedEventCloud(const EventClouds& clouds) {
  PointCloud c;
  bool anyNormal = false;
  for (const auto* part : {&clouds.tactile, &clouds.positive, &clouds.negative})
    for (const auto& p : *part) {
      c.points.push_back(p.position);
      c.normals.push_back(p.normal);
      anyNormal = anyNormal || p.normal != Eigen::Vector3d::Zero();
    }
  if (!anyNormal) c.normals.clear();
  return c;
}

RegistrationInput registrationInput(const EventClouds& clouds) {
  RegistrationInput input;
  input.contacts = combinedEventCloud(clouds);
  input.freeSpace.reserve(clouds.freeSpace.size());
  for (const auto& f : clouds.freeSpace) input.freeSpace.push_back(f.position);
  return input;
}

std::vector<Eigen::Vector3d> transformPoints(const std::vector<CloudPoint>& points,
                                             const Eigen::Matrix4d& transform) {
  std::vector<Eigen::Vector3d> out;
  out.reserve(points.size());
  for (const auto& p : points) out.push_back((transform * p.position.homogeneous()).head<3>());
  return out;
}

Pipeline::Pipeline(const Session& session, PointCloud modelCloud, EventDetectorOptions detectorOptions)
    : session_(session), model_(std::move(modelCloud)),
      detector_(std::make_unique<EventDetector>(session, detectorOptions)) {
  // Without a model (the format makes it optional) detection still runs; registration and
  // density refuse (requireModel). A model with points must be a valid target.
  if (!model_.points.empty()) registrationEngine_.setTarget(model_);
}

void Pipeline::requireModel(const char* stage) const {
  if (model_.points.empty())
    throw Error(std::string("no model points: open a model before ") + stage +
                " (the session has none, or the model cloud is empty)");
}

Pipeline::~Pipeline() = default;

const DetectionResult& Pipeline::detect(const DetectionParams& params, const Progress& progress) {
  detection_ = detector_->detect(params, annotations_, progress);
  // The clouds changed: the old registration no longer describes them.
  registration_.reset();
  densityStale_ = true;
  return *detection_;
}

void Pipeline::setAnnotations(Annotations annotations) {
  validateAnnotations(session_, annotations);
  annotations_ = std::move(annotations);
  // The clouds the current detection, registration and density were made from no longer hold:
  // they are dropped until the next detect(), which applies the new labels.
  detection_.reset();
  registration_.reset();
  densityStale_ = true;
}

const RegistrationResult& Pipeline::registerEvents(const RegistrationParams& params,
                                                   const ManualSeed& seed,
                                                   const Progress& progress) {
  requireModel("registering the events");
  if (!detection_) throw Error("detect events before registering them");
  RegistrationInput c = registrationInput(detection_->clouds);
  pairFit_.reset();
  if (!seed.pairs.empty()) {
    pairFit_ = fitRigidFromPairs(seed.pairs);
    c.pairs = seed.pairs;  // constraints of the refinement from their fit (the GUI's alike)
    registration_ = registrationEngine_.align(c, params, &pairFit_->transform, progress);
  } else if (seed.transform) {
    registration_ = registrationEngine_.align(c, params, &*seed.transform, progress);
  } else {
    registration_ = registrationEngine_.align(c, params, nullptr, progress);
  }
  registrationParams_ = params;
  densityStale_ = true;
  return *registration_;
}

const RegistrationResult& Pipeline::useTransform(const Eigen::Matrix4d& transform,
                                                 const RegistrationParams& params) {
  if (!detection_) throw Error("detect events before registering them");
  pairFit_.reset();
  registration_ =
      registrationEngine_.score(registrationInput(detection_->clouds), transform, params);
  registrationParams_ = params;
  densityStale_ = true;
  return *registration_;
}

std::vector<std::string> suggestionArrays(const Session& session) {
  std::vector<std::string> arrays = session.localizationArrays;
  if (arrays.empty() && !session.actuationArray.empty()) arrays.push_back(session.actuationArray);
  if (arrays.empty()) throw Error("the session names no localization array to touch with");
  return arrays;
}

std::vector<NextTouch> Pipeline::nextTouches(const SuggestParams& params) {
  if (!detection_ || !registration_) throw Error("register the events before suggesting touches");
  if (registration_->confident || params.count <= 0) return {};
  const std::vector<std::string> arrays = suggestionArrays(session_);
  // The registration's own parameters: the field and the scorer's terms must be the ones it used.
  return registrationEngine_.suggestTouches(registrationInput(detection_->clouds), *registration_,
                                            registrationParams_, arrays, params);
}

Eigen::Matrix4d Pipeline::modelFromRobot() const {
  return registration_ ? registration_->transform : Eigen::Matrix4d::Identity();
}

const DensityResult& Pipeline::density(const DensityParams& params) {
  requireModel("estimating the density");
  if (!detection_) throw Error("detect events before estimating the density");
  const bool same = densityParams_ && densityParams_->radius == params.radius &&
                    densityParams_->minEvidence == params.minEvidence &&
                    densityParams_->peakMinEvidence == params.peakMinEvidence;
  if (density_ && same && !densityStale_) return *density_;
  const Eigen::Matrix4d T = modelFromRobot();
  density_ = estimateDensity(model_.points, transformPoints(detection_->clouds.positive, T),
                             transformPoints(detection_->clouds.negative, T), params);
  // F's range over the registration's hypotheses. The cache stays right: a new registration
  // (and with it new hypotheses) marks the density stale. One hypothesis needs no second pass:
  // its spread is 0 wherever F is defined, as densitySpread would give.
  if (registration_) {
    std::vector<Eigen::Matrix4d> transforms;
    for (const auto& h : registration_->hypotheses) transforms.push_back(h.transform);
    if (transforms.empty()) transforms.push_back(T);
    if (transforms.size() == 1 && transforms.front() == T) {
      density_->spread.resize(density_->F.size());
      for (std::size_t i = 0; i < density_->F.size(); ++i)
        density_->spread[i] = std::isnan(density_->F[i]) ? density_->F[i] : 0.0f;
    } else {
      std::vector<Eigen::Vector3d> positives, negatives;
      for (const auto& p : detection_->clouds.positive) positives.push_back(p.position);
      for (const auto& p : detection_->clouds.negative) negatives.push_back(p.position);
      density_->spread = densitySpread(model_.points, positives, negatives, transforms, params);
    }
  }
  densityParams_ = params;
  densityStale_ = false;
  return *density_;
}

}  // namespace actuate
