#include "PoseAnalysis.h"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <numeric>

namespace actuate {

namespace {

// A contact's normal term is capped at this (1 - cos, about 45 degrees): an array pressed
// against an edge or a rim does not lie flat on either face, and such contacts must not outweigh
// the rest.
constexpr double kNormalGapCap = 0.3;

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

Eigen::Vector3d apply(const Eigen::Matrix4d& t, const Eigen::Vector3d& p) {
  return t.topLeftCorner<3, 3>() * p + t.topRightCorner<3, 1>();
}

double meanOf(const std::vector<double>& v) {
  return v.empty() ? 0.0 : std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}

// Standard error of the mean of v.
double standardError(const std::vector<double>& v) {
  if (v.size() < 2) return 0;
  const double m = meanOf(v);
  double ss = 0;
  for (double x : v) ss += (x - m) * (x - m);
  return std::sqrt(ss / static_cast<double>(v.size() - 1) / static_cast<double>(v.size()));
}

Eigen::Vector3d centroidOf(const std::vector<Eigen::Vector3d>& pts, const Eigen::Matrix4d& t) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& p : pts) c += apply(t, p);
  return pts.empty() ? c : Eigen::Vector3d(c / static_cast<double>(pts.size()));
}

}  // namespace

Eigen::Matrix4d screwMotion(const Eigen::Vector3d& axis, const Eigen::Vector3d& point, double radians,
                            const Eigen::Vector3d& along) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  const Eigen::Matrix3d r = Eigen::AngleAxisd(radians, axis.normalized()).toRotationMatrix();
  m.topLeftCorner<3, 3>() = r;
  m.topRightCorner<3, 1>() = point - r * point + along;
  return m;
}

ScoreSettings scoreSettings(const RegistrationParams& params, const DistanceField& field,
                            const ScoreTerms& terms) {
  ScoreSettings s;
  s.truncation = params.inlierDistance > 0 ? params.inlierDistance : 0.01;
  s.inlierDistance = s.truncation;
  bool anyNormal = false;
  for (const auto& n : terms.normals) anyNormal = anyNormal || n.squaredNorm() > 0.25;
  s.useNormals = params.useNormals && anyNormal && terms.normals.size() == terms.contacts.size();
  s.useFreeSpace = params.useFreeSpace && !terms.freeSpace.empty() && field.isSigned();
  s.normalWeight = std::max(0.0, params.normalWeight);
  s.freeSpaceWeight = std::max(0.0, params.freeSpaceWeight);
  const double q = 0.25 * field.voxel();
  s.floor = q * q;
  return s;
}

double freeSpaceFactor(const ScoreTerms& terms) {
  if (terms.contacts.empty()) return 0;
  const double total = terms.freeSpaceTotal > 0 ? terms.freeSpaceTotal : static_cast<double>(terms.freeSpace.size());
  return total / static_cast<double>(terms.contacts.size());
}

PoseScore scorePose(const DistanceField& field, const ScoreTerms& terms, const Eigen::Matrix4d& t,
                    const ScoreSettings& s) {
  PoseScore out;
  const double tau2 = s.truncation * s.truncation;
  const Eigen::Matrix3d r = t.topLeftCorner<3, 3>();
  out.perContact.resize(terms.contacts.size());
  int inliers = 0, normalCount = 0;
  double cost = 0, normalSum = 0;
  for (std::size_t i = 0; i < terms.contacts.size(); ++i) {
    const Eigen::Vector3d p = apply(t, terms.contacts[i]);
    const double d = field.distance(p);
    const double point = std::min(d * d, tau2);
    cost += point;
    if (std::abs(d) <= s.inlierDistance) ++inliers;
    double e = point;
    if (s.useNormals && terms.normals[i].squaredNorm() > 0.25) {
      double gap = kNormalGapCap;  // an outlier's normal says nothing: it pays the most
      if (std::abs(d) <= s.truncation) {
        const double c = field.surfaceNormal(p).dot(r * terms.normals[i]);
        gap = std::min(kNormalGapCap, 1.0 - (field.isSigned() ? c : std::abs(c)));
        normalSum += gap;
        ++normalCount;
      }
      e += s.normalWeight * tau2 * gap;
    }
    out.perContact[i] = e;
  }
  const double n = std::max<double>(1.0, static_cast<double>(terms.contacts.size()));
  out.cost = cost / n;
  out.inlierFraction = inliers / n;
  out.normalCost = normalCount ? normalSum / normalCount : 0.0;
  double fs = 0;
  if (s.useFreeSpace) {
    for (const auto& q : terms.freeSpace) {
      const double depth = std::max(0.0, -field.distance(apply(t, q)) - s.freeSpaceMargin);
      fs += std::min(depth * depth, tau2);
    }
    out.freeSpaceCost = fs / static_cast<double>(terms.freeSpace.size());
  }
  out.freeSpaceTerm = s.freeSpaceWeight * freeSpaceFactor(terms) * out.freeSpaceCost;
  out.objective = meanOf(out.perContact) + out.freeSpaceTerm;
  return out;
}

double noiseOf(const PoseScore& best, const ScoreSettings& s) {
  return std::max(2.0 * standardError(best.perContact), s.floor);
}

bool withinNoise(const PoseScore& best, const PoseScore& other, const ScoreSettings& s) {
  std::vector<double> delta(best.perContact.size());
  for (std::size_t i = 0; i < delta.size(); ++i) delta[i] = other.perContact[i] - best.perContact[i];
  const double diff = meanOf(delta) + (other.freeSpaceTerm - best.freeSpaceTerm);
  return diff <= std::max(2.0 * standardError(delta), s.floor);
}

double displacement(const std::vector<Eigen::Vector3d>& points, const Eigen::Matrix4d& a,
                    const Eigen::Matrix4d& b) {
  double sum = 0;
  for (const auto& p : points) sum += (apply(a, p) - apply(b, p)).squaredNorm();
  return points.empty() ? 0.0 : std::sqrt(sum / static_cast<double>(points.size()));
}

std::vector<PoseHypothesis> selectHypotheses(const DistanceField& field, const ScoreTerms& terms,
                                             const std::vector<Eigen::Matrix4d>& candidates,
                                             const ScoreSettings& s, int max, bool firstIsChosen) {
  struct Scored {
    Eigen::Matrix4d t;
    PoseScore score;
  };
  std::vector<Scored> all;
  for (const auto& c : candidates)
    if (c.allFinite()) all.push_back({c, scorePose(field, terms, c, s)});
  std::stable_sort(all.begin() + (firstIsChosen && !all.empty() ? 1 : 0), all.end(),
                   [](const Scored& a, const Scored& b) { return a.score.objective < b.score.objective; });
  std::vector<PoseHypothesis> out;
  std::vector<const Scored*> kept;
  for (const auto& c : all) {
    // Every candidate is tested: the paired test is not monotone in the objective.
    if (!kept.empty() && !withinNoise(kept.front()->score, c.score, s)) continue;
    bool distinct = true;
    for (const Scored* k : kept)
      if (displacement(terms.contacts, k->t, c.t) <= s.inlierDistance) distinct = false;
    if (!distinct) continue;
    kept.push_back(&c);
    PoseHypothesis h;
    h.transform = c.t;
    h.cost = c.score.cost;
    h.inlierFraction = c.score.inlierFraction;
    h.normalCost = c.score.normalCost;
    h.freeSpaceCost = c.score.freeSpaceCost;
    h.objective = c.score.objective;
    out.push_back(h);
    if (static_cast<int>(out.size()) >= std::max(1, max)) break;
  }
  return out;
}

double pairObjective(const PairTerm& pairs, const Eigen::Matrix4d& t, const ScoreSettings& s,
                     std::size_t contacts) {
  if (pairs.pairs.empty()) return 0;
  double sum = 0;
  for (const auto& p : pairs.pairs) sum += (apply(t, p.source) - p.target).squaredNorm();
  const double n = std::max<double>(1.0, static_cast<double>(contacts));
  return s.truncation * s.truncation * sum / (pairs.sigma * pairs.sigma) / n;
}

Eigen::Matrix4d refineOnField(const DistanceField& field, const ScoreTerms& terms, Eigen::Matrix4d t,
                              const ScoreSettings& s, double startTruncation, int iterationsPerStage,
                              const PairTerm* pairs) {
  std::vector<double> stages;
  for (double tau = std::max(startTruncation, s.truncation); tau > s.truncation * 1.01; tau *= 0.6)
    stages.push_back(tau);
  stages.push_back(s.truncation);
  const double nContacts = std::max<double>(1.0, static_cast<double>(terms.contacts.size()));
  const double fsWeight =
      s.useFreeSpace && !terms.freeSpace.empty()
          ? std::sqrt(s.freeSpaceWeight * freeSpaceFactor(terms) * nContacts / static_cast<double>(terms.freeSpace.size()))
          : 0.0;
  for (double tau : stages)
    for (int it = 0; it < iterationsPerStage; ++it) {
      const Eigen::Vector3d c = centroidOf(terms.contacts, t);
      Matrix6d h = Matrix6d::Zero();
      Vector6d g = Vector6d::Zero();
      int used = 0;
      auto add = [&](const Eigen::Vector3d& p, double w, bool freeSpace) {
        const double d = field.distance(p);
        if (freeSpace ? !(d < -s.freeSpaceMargin) : !(std::abs(d) < tau)) return;
        const std::uint32_t k = field.nearestIndex(p);
        const Eigen::Vector3d& n = field.normal(k);
        // The plane distance to the nearest model point: smooth, unlike |d| of an unsigned field.
        const double r = freeSpace ? d + s.freeSpaceMargin : n.dot(p - field.point(k));
        Vector6d a;
        a << (p - c).cross(n), n;
        h += w * w * a * a.transpose();
        g += w * w * a * r;
        ++used;
      };
      for (const auto& q : terms.contacts) add(apply(t, q), 1.0, false);
      // The normal term, w tau^2 (1 - cos) ~ w tau^2 |m - n|^2 / 2 for the contact's normal m
      // (turned by the pose) and the model's n there: a turn w moves m by w x m.
      if (s.useNormals) {
        const double wn = s.normalWeight * tau * tau / 2;
        const Eigen::Matrix3d r = t.topLeftCorner<3, 3>();
        for (std::size_t i = 0; i < terms.contacts.size(); ++i) {
          if (terms.normals[i].squaredNorm() < 0.25) continue;
          const Eigen::Vector3d p = apply(t, terms.contacts[i]);
          if (!(std::abs(field.distance(p)) < tau)) continue;
          Eigen::Vector3d n = field.surfaceNormal(p);
          const Eigen::Vector3d m = r * terms.normals[i];
          if (!field.isSigned() && n.dot(m) < 0) n = -n;
          if (1.0 - n.dot(m) >= kNormalGapCap) continue;  // capped: no gradient
          Eigen::Matrix<double, 3, 6> j = Eigen::Matrix<double, 3, 6>::Zero();
          j.leftCols<3>() << 0, m.z(), -m.y(), -m.z(), 0, m.x(), m.y(), -m.x(), 0;  // -[m]x
          h += wn * j.transpose() * j;
          g += wn * j.transpose() * (m - n);
        }
      }
      if (fsWeight > 0)
        for (const auto& q : terms.freeSpace) add(apply(t, q), fsWeight, true);
      // Each pair: e = T source - target, moved by w x (p - c) + v; weighted so that w^2 |e|^2
      // is the pair's share of the objective (times the contacts), as a contact's d^2 is.
      if (pairs && !pairs->pairs.empty()) {
        const double wp = s.truncation / pairs->sigma;
        for (const auto& pair : pairs->pairs) {
          const Eigen::Vector3d p = apply(t, pair.source);
          const Eigen::Vector3d q = p - c;
          Eigen::Matrix<double, 3, 6> j;
          j.leftCols<3>() << 0, q.z(), -q.y(), -q.z(), 0, q.x(), q.y(), -q.x(), 0;  // -[q]x
          j.rightCols<3>() = Eigen::Matrix3d::Identity();
          h += wp * wp * j.transpose() * j;
          g += wp * wp * j.transpose() * (p - pair.target);
          ++used;
        }
      }
      if (used < 3) break;
      // Directions the residuals do not constrain are left alone (eigenvalue floor).
      const Eigen::SelfAdjointEigenSolver<Matrix6d> eigen(h);
      const double top = eigen.eigenvalues().maxCoeff();
      if (!(top > 0)) break;
      Vector6d x = Vector6d::Zero();
      for (int i = 0; i < 6; ++i)
        if (eigen.eigenvalues()(i) > 1e-6 * top)
          x -= eigen.eigenvectors().col(i) * (eigen.eigenvectors().col(i).dot(g) / eigen.eigenvalues()(i));
      const Eigen::Vector3d w = x.head<3>();
      const Eigen::Matrix4d step =
          screwMotion(w.norm() > 0 ? Eigen::Vector3d(w.normalized()) : Eigen::Vector3d::UnitZ(), c, w.norm(), x.tail<3>());
      t = step * t;
      if (x.head<3>().norm() < 1e-5 && x.tail<3>().norm() < 1e-6) break;
    }
  return t;
}

Eigen::Matrix4d polishOnScore(const DistanceField& field, const ScoreTerms& terms, Eigen::Matrix4d t,
                              const ScoreSettings& s, const PairTerm* pairs) {
  auto objective = [&](const Eigen::Matrix4d& pose) {
    const double o = scorePose(field, terms, pose, s).objective;
    return pairs ? o + pairObjective(*pairs, pose, s, terms.contacts.size()) : o;
  };
  double best = objective(t);
  double turn = 4.0 * M_PI / 180.0, slide = 0.004;
  while (turn > 0.05 * M_PI / 180.0 || slide > 0.00005) {
    bool improved = true;
    for (int round = 0; round < 8 && improved; ++round) {
      improved = false;
      const Eigen::Vector3d c = centroidOf(terms.contacts, t);
      Eigen::Matrix4d bestStep = Eigen::Matrix4d::Identity();
      for (int axis = 0; axis < 6; ++axis)
        for (double sign : {1.0, -1.0}) {
          const Eigen::Vector3d e = Eigen::Vector3d::Unit(axis % 3);
          const Eigen::Matrix4d step = axis < 3 ? screwMotion(e, c, sign * turn)
                                                : screwMotion(e, c, 0.0, sign * slide * e);
          const double o = objective(step * t);
          if (o < best) {
            best = o;
            bestStep = step;
            improved = true;
          }
        }
      if (improved) t = bestStep * t;
    }
    turn *= 0.5;
    slide *= 0.5;
  }
  return t;
}

Vector6d informationRow(const Eigen::Vector3d& p, const Eigen::Vector3d& n, const Eigen::Vector3d& c,
                        double scale) {
  Vector6d a;
  a << scale * (p - c).cross(n), n;
  return a;
}

Matrix6d informationMatrix(const DistanceField& field, const ScoreTerms& terms, const Eigen::Matrix4d& t,
                           const ScoreSettings& s, Eigen::Vector3d* centroid, double* radius) {
  std::vector<Eigen::Vector3d> moved, normals;
  for (const auto& q : terms.contacts) {
    const Eigen::Vector3d p = apply(t, q);
    if (!(std::abs(field.distance(p)) <= s.truncation)) continue;
    moved.push_back(p);
    normals.push_back(field.surfaceNormal(p));
  }
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& p : moved) c += p;
  if (!moved.empty()) c /= static_cast<double>(moved.size());
  double r2 = 0;
  for (const auto& p : moved) r2 += (p - c).squaredNorm();
  const double l = moved.empty() ? 1.0 : std::max(1e-3, std::sqrt(r2 / static_cast<double>(moved.size())));
  Matrix6d h = Matrix6d::Zero();
  for (std::size_t i = 0; i < moved.size(); ++i) {
    const Vector6d a = informationRow(moved[i], normals[i], c, l);
    h += a * a.transpose();
  }
  if (centroid) *centroid = c;
  if (radius) *radius = l;
  return h;
}

std::vector<UnconstrainedDirection> unconstrainedDirections(const DistanceField& field,
                                                            const ScoreTerms& terms,
                                                            const Eigen::Matrix4d& t,
                                                            const ScoreSettings& s,
                                                            double rotationToleranceDeg,
                                                            double translationTolerance) {
  std::vector<UnconstrainedDirection> out;
  if (terms.contacts.size() < 3) return out;
  Eigen::Vector3d c;
  double l = 1;
  const Matrix6d h = informationMatrix(field, terms, t, s, &c, &l);
  const PoseScore base = scorePose(field, terms, t, s);
  const double noise = noiseOf(base, s);
  const double n = static_cast<double>(terms.contacts.size());
  const double rotTol = rotationToleranceDeg * M_PI / 180.0;
  // Candidates, from the quadratic model of the cost (mean cost = x^T (H / n) x, rotation rows
  // scaled by l): slides from the translation block alone (the pose keeps its rotation), turns
  // from the rotation block's Schur complement (the translation follows each turn as well as
  // it can, which places the turn's axis). A candidate must let the pose move by more than
  // half a tolerance before the cost rises by the noise; the profile below decides.
  struct Candidate {
    UnconstrainedDirection::Type type;
    Eigen::Vector3d axis, point;
  };
  std::vector<Candidate> candidates;
  const Eigen::Matrix3d hrr = h.topLeftCorner<3, 3>() / (l * l), hrt = h.topRightCorner<3, 3>() / l,
                        htt = h.bottomRightCorner<3, 3>();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> te(htt);
  const double ttop = std::max(te.eigenvalues().maxCoeff(), 1e-30);
  Eigen::Matrix3d httPinv = Eigen::Matrix3d::Zero();
  for (int i = 0; i < 3; ++i) {
    const double lambda = te.eigenvalues()(i);
    if (lambda > 1e-9 * ttop) httPinv += te.eigenvectors().col(i) * te.eigenvectors().col(i).transpose() / lambda;
    const double reach = lambda > 0 ? std::sqrt(noise / (lambda / n)) : std::numeric_limits<double>::infinity();
    if (reach > 0.5 * translationTolerance)
      candidates.push_back({UnconstrainedDirection::Type::Translation, te.eigenvectors().col(i), c});
  }
  const Eigen::Matrix3d schur = hrr - hrt * httPinv * hrt.transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> re(0.5 * (schur + schur.transpose()));
  for (int i = 0; i < 3; ++i) {
    const double lambda = std::max(0.0, re.eigenvalues()(i));
    const double reach = lambda > 0 ? std::sqrt(noise / (lambda / n)) : std::numeric_limits<double>::infinity();
    if (!(reach > 0.5 * rotTol)) continue;
    const Eigen::Vector3d w = re.eigenvectors().col(i);
    const Eigen::Vector3d v = -httPinv * hrt.transpose() * w;  // the translation that follows a unit turn
    candidates.push_back({UnconstrainedDirection::Type::Rotation, w, c + w.cross(v)});
  }
  const double extent = field.box().sizes().norm();
  for (const Candidate& cand : candidates) {
    UnconstrainedDirection d;
    d.type = cand.type;
    d.axis = cand.axis.normalized();
    d.point = cand.point;
    double limit = 0, tolerance = 0;
    std::function<Eigen::Matrix4d(double)> move;
    if (d.type == UnconstrainedDirection::Type::Rotation) {
      limit = M_PI;
      tolerance = rotTol;
      move = [axis = d.axis, point = d.point](double a) { return screwMotion(axis, point, a); };
    } else {
      limit = extent;
      tolerance = translationTolerance;
      move = [axis = d.axis](double a) {
        Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
        m.topRightCorner<3, 1>() = a * axis;
        return m;
      };
    }
    if (!d.axis.allFinite()) continue;
    // Profile: step out both ways until the objective rises above the noise.
    const int steps = 90;
    double reach = 0;
    bool bounded = false;
    for (double sign : {1.0, -1.0}) {
      double last = 0;
      bool hit = false;
      for (int k = 1; k <= steps; ++k) {
        const double a = sign * limit * k / steps;
        const PoseScore sc = scorePose(field, terms, move(a) * t, s);
        if (sc.objective - base.objective > noise) {
          hit = true;
          break;
        }
        last = std::abs(a);
      }
      reach = std::max(reach, last);
      bounded = bounded || hit;
      if (!hit) {
        bounded = false;
        reach = limit;
        break;
      }
    }
    if (reach < tolerance) continue;
    if (bounded) d.range = d.type == UnconstrainedDirection::Type::Rotation ? reach * 180.0 / M_PI : reach;
    // Canonical sign for a stable report: the largest axis component positive.
    Eigen::Index big;
    d.axis.cwiseAbs().maxCoeff(&big);
    if (d.axis(big) < 0) d.axis = -d.axis;
    out.push_back(d);
  }
  return out;
}

}  // namespace actuate
