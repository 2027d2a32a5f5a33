#pragma once
// The whole method on one session: detection -> clouds -> registration onto the model cloud P ->
// density on P. Each stage keeps its result and is recomputed only when its own parameters or an
// earlier stage change (a new d recomputes only the density; a new sigma re-detects, and the
// registration then waits for an explicit request).
#include <Eigen/Core>
#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include "DensityEstimator.h"
#include "EventDetector.h"
#include "Mesh.h"
#include "NextTouches.h"
#include "Registration.h"
#include "Session.h"

namespace actuate {

struct PipelineParams {
  DetectionParams detection;
  RegistrationParams registration;
  DensityParams density;
  SuggestParams suggest;  // where to touch next (model/NextTouches.h)
};

// A manual seed: an explicit transform, or point pairs (C point, P point) fitted rigidly.
struct ManualSeed {
  std::optional<Eigen::Matrix4d> transform;
  std::vector<PointPair> pairs;
  bool empty() const { return !transform && pairs.empty(); }
};

// C = T u A+ u A-, in the robot frame. Its normals are the points' contact normals (the
// object's outward normal, the array's -z at the point's time), a zero vector where a point's is
// unknown; empty when no point's is known (then the cloud has no normals at all).
PointCloud combinedEventCloud(const EventClouds& clouds);
// What registration gets from the clouds: C with its contact normals (combinedEventCloud) and
// the free-space points' positions.
RegistrationInput registrationInput(const EventClouds& clouds);
// The arrays a suggested touch may use: the session's localization arrays, else its actuation
// array. Throws Error when the session names neither (Pipeline::nextTouches and the workbench).
std::vector<std::string> suggestionArrays(const Session& session);
// Points of a cloud mapped by a 4x4 transform.
std::vector<Eigen::Vector3d> transformPoints(const std::vector<CloudPoint>& points,
                                             const Eigen::Matrix4d& transform);

class Pipeline {
 public:
  using Progress = std::function<bool(double)>;
  // Keeps a reference to the session; the model cloud is copied. An empty model cloud (a session
  // without a model) is accepted: detect() works, registerEvents() and density() throw Error
  // ("no model points"). A model cloud with points must be a valid registration target (at least
  // 3 points, all finite), or this throws Error. The detector is made with detectorOptions
  // (a one-shot run needs no sorted rows: EventDetectorOptions::keepSortedRows).
  Pipeline(const Session& session, PointCloud modelCloud, EventDetectorOptions detectorOptions = {});
  ~Pipeline();

  // Detection with the annotations set by setAnnotations (none by default).
  const DetectionResult& detect(const DetectionParams& params, const Progress& progress = {});
  // The researcher's labels, applied by every later detect() (EventDetector::detect). Throws
  // Error when they do not fit the session (validateAnnotations).
  void setAnnotations(Annotations annotations);
  const Annotations& annotations() const { return annotations_; }
  // Registers C onto P (registrationInput: contacts with normals and free space) by the
  // parameters' method, or ICP from the seed when one is given. Needs detect().
  const RegistrationResult& registerEvents(const RegistrationParams& params,
                                           const ManualSeed& seed = {},
                                           const Progress& progress = {});
  // Takes `transform` (robot -> model) as the registration, exactly as it is (no SAC-IA, no ICP):
  // a transform stored in a project or made by hand. Its figures are Registration::score's.
  // Needs detect().
  const RegistrationResult& useTransform(const Eigen::Matrix4d& transform,
                                         const RegistrationParams& params);
  // Where to touch next to settle the registration, touching with the session's localization
  // arrays (its actuation array when it names none): empty when the registration is confident
  // or params.count is 0. Needs a registration.
  std::vector<NextTouch> nextTouches(const SuggestParams& params);
  // Uses the registration's transform (identity before any registration). Needs detect().
  const DensityResult& density(const DensityParams& params);

  const Session& session() const { return session_; }
  const PointCloud& modelCloud() const { return model_; }
  const DetectionResult* detection() const { return detection_ ? &*detection_ : nullptr; }
  const RegistrationResult* registration() const { return registration_ ? &*registration_ : nullptr; }
  const std::optional<PairFit>& pairFit() const { return pairFit_; }
  Eigen::Matrix4d modelFromRobot() const;
  EventDetector& detector() { return *detector_; }

 private:
  // Throws Error("no model points: ...") when the model cloud is empty.
  void requireModel(const char* stage) const;

  const Session& session_;
  PointCloud model_;
  std::unique_ptr<EventDetector> detector_;
  Registration registrationEngine_;
  Annotations annotations_;
  std::optional<DetectionResult> detection_;
  std::optional<RegistrationResult> registration_;
  RegistrationParams registrationParams_;  // what registration_ was made with
  std::optional<PairFit> pairFit_;
  std::optional<DensityResult> density_;
  std::optional<DensityParams> densityParams_;
  bool densityStale_ = true;
};

}  // namespace actuate
