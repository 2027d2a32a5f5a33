#include "app/gui/RegistrationPanel.h"

#include <QDoubleSpinBox>
#include <QGridLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QIcon>
#include <QLabel>
#include <QPushButton>
#include <QTableWidget>
#include <QVBoxLayout>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "app/gui/Document.h"
#include "app/gui/Feedback.h"
#include "model/PoseAnalysis.h"
#include "model/RegistrationEvaluation.h"
#include "widgets/ModelView.h"
#include "widgets/Scene.h"

namespace actuate {

namespace {

// The project file's words for how the transform was made, as a person says them.
QString originText(const std::string& origin) {
  if (origin == "registration") return "SAC-IA + ICP registration";
  if (origin == "refinement") return "ICP refinement of the previous transform";
  if (origin == "pairs") return "a fit to the point pairs";
  if (origin == "pairs+icp") return "a fit to the point pairs, then ICP";
  if (origin == "seed+icp") return "ICP from the project's seed";
  if (origin == "hypothesis") return "a hypothesis chosen from the list";
  if (origin == "manual") return "a move by hand";
  return "nothing yet (the identity)";
}

QTableWidget* makeTable(const QStringList& headers, QWidget* parent) {
  auto* t = new QTableWidget(0, headers.size(), parent);
  t->setHorizontalHeaderLabels(headers);
  t->horizontalHeader()->setSectionResizeMode(QHeaderView::ResizeToContents);
  t->verticalHeader()->setVisible(false);
  t->setEditTriggers(QAbstractItemView::NoEditTriggers);
  t->setSelectionBehavior(QAbstractItemView::SelectRows);
  t->setSelectionMode(QAbstractItemView::SingleSelection);
  t->setMinimumHeight(90);
  return t;
}

QTableWidgetItem* cell(const QString& text) {
  auto* item = new QTableWidgetItem(text);
  item->setTextAlignment(Qt::AlignRight | Qt::AlignVCenter);
  return item;
}

}  // namespace

QString describeUnconstrained(const UnconstrainedDirection& u) {
  // Named by the nearest model axis when within 10 degrees of it (either sign), else a vector.
  const Eigen::Vector3d axis = u.axis.normalized();
  Eigen::Index i = 0;
  axis.cwiseAbs().maxCoeff(&i);
  const bool named = std::abs(axis[i]) >= std::cos(10.0 * 3.14159265358979323846 / 180.0);
  const QString name = named ? QString(QLatin1Char("xyz"[i]))
                             : QString("(%1, %2, %3)").arg(axis.x(), 0, 'f', 2).arg(axis.y(), 0, 'f', 2).arg(axis.z(), 0, 'f', 2);
  if (u.type == UnconstrainedDirection::Type::Translation) {
    const QString what = QString("slide along %1 (model frame)").arg(name);
    if (!u.range) return what + " is free over the whole model";
    return what + QString(" is not fixed by the touches (\u00b1%1 mm)").arg(*u.range * 1000, 0, 'f', 0);
  }
  const QString what = named ? QString("turn about the %1 axis").arg(name) : QString("turn about %1").arg(name);
  if (!u.range) return what + " is free";
  return what + QString(" is not fixed by the touches (\u00b1%1\u00b0)").arg(*u.range, 0, 'f', 0);
}

QString uncertaintyText(const RegistrationResult& score, bool hasNextTouches) {
  if (score.confident) return {};
  QStringList reasons;
  if (score.hypotheses.size() > 1)
    reasons << QString("%1 poses fit equally well").arg(score.hypotheses.size());
  for (const UnconstrainedDirection& u : score.unconstrained) reasons << describeUnconstrained(u);
  if (reasons.isEmpty()) reasons << "the registration is not confident";
  QString text = "<b>Not sure:</b> " + reasons.join("; ").toHtmlEscaped() + ".";
  if (hasNextTouches) text += " The next touches (numbered on the model) would settle it.";
  return text;
}

QString evaluationHtml(const RegistrationEvaluation& e) {
  QString html = QString("Rotation error %1&deg;, translation error %2 mm (%3)<br>"
                         "The functional point lands %4 mm from the truth<br>")
                     .arg(e.rotationErrorDeg, 0, 'f', 2)
                     .arg(e.translationError * 1000, 0, 'f', 1)
                     .arg(e.within ? "within tolerance" : "outside tolerance")
                     .arg(e.functionalPointMoved * 1000, 0, 'f', 1);
  html += e.truthAmongHypotheses
              ? QString("The truth is among the %1 hypotheses").arg(e.hypotheses)
              : QString("The truth is <b>not</b> among the %1 hypotheses").arg(e.hypotheses);
  html += "<br>";
  if (e.confidentWrong)
    html += "<b style='color:#c00000'>Confident and wrong</b>";
  else if (e.confident)
    html += "Confident, and right";
  else
    html += e.right ? "Not confident (the pose shown is right)" : "Not confident (the pose shown is wrong)";
  return html;
}

RegistrationPanel::RegistrationPanel(Document* doc, ModelView* view, const Feedback* feedback, QWidget* parent)
    : QWidget(parent), doc_(doc), view_(view), feedback_(feedback) {
  auto* layout = new QVBoxLayout(this);
  auto* buttons = new QHBoxLayout;
  register_ = new QPushButton(QIcon(":/icons/register.svg"), "Register", this);
  register_->setToolTip("SAC-IA (FPFH) then ICP, from scratch");
  refine_ = new QPushButton(QIcon(":/icons/refine.svg"), "Refine with ICP", this);
  refine_->setToolTip("ICP from the current transform");
  buttons->addWidget(register_);
  buttons->addWidget(refine_);
  layout->addLayout(buttons);
  connect(register_, &QPushButton::clicked, this, [this] { doc_->requestRegistration(false); });
  connect(refine_, &QPushButton::clicked, this, [this] { doc_->requestRegistration(true); });
  report_ = new QLabel("Not registered yet.", this);
  report_->setObjectName("RegistrationReport");
  report_->setWordWrap(true);
  report_->setTextFormat(Qt::RichText);
  report_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  layout->addWidget(report_);

  // The poses that fit as well as the one shown: choosing one is one undo step.
  layout->addWidget(new QLabel("<b>Hypotheses</b> (poses within the noise of the best)", this));
  hypotheses_ = makeTable({"#", "objective RMS mm", "fit RMS mm", "inliers %", "moves C mm"}, this);
  hypotheses_->setObjectName("HypothesesTable");
  hypotheses_->setToolTip("Double-click a row, or select it and click Use this pose. \"moves C\": "
                          "RMS displacement of the event cloud from the best pose");
  layout->addWidget(hypotheses_, 1);
  useHypothesis_ = new QPushButton("Use this pose", this);
  layout->addWidget(useHypothesis_);
  connect(useHypothesis_, &QPushButton::clicked, this, [this] { useHypothesis(hypotheses_->currentRow()); });
  connect(hypotheses_, &QTableWidget::cellDoubleClicked, this, [this](int row, int) { useHypothesis(row); });

  layout->addWidget(new QLabel("<b>Next touches</b> (would settle the registration)", this));
  touches_ = makeTable({"#", "model point (m)", "array", "gain"}, this);
  touches_->setObjectName("NextTouchesTable");
  layout->addWidget(touches_, 1);
  exportTouches_ = new QPushButton("Export next touches...", this);
  exportTouches_->setToolTip("As JSON for the robot: the objects of transform.json's next_touches");
  layout->addWidget(exportTouches_);
  connect(exportTouches_, &QPushButton::clicked, this, &RegistrationPanel::exportNextTouchesRequested);

  evaluation_ = new QGroupBox("Against ground truth", this);
  evaluation_->setObjectName("EvaluationGroup");
  auto* evaluationLayout = new QVBoxLayout(evaluation_);
  evaluationText_ = new QLabel(evaluation_);
  evaluationText_->setWordWrap(true);
  evaluationText_->setTextFormat(Qt::RichText);
  evaluationText_->setTextInteractionFlags(Qt::TextSelectableByMouse);
  evaluationLayout->addWidget(evaluationText_);
  evaluation_->setVisible(false);
  layout->addWidget(evaluation_);

  layout->addWidget(new QLabel("<b>Point pairs</b> (event point, then model point)", this));
  pairs_ = new QTableWidget(0, 3, this);
  pairs_->setHorizontalHeaderLabels({"event point (robot, m)", "model point (m)", "residual mm"});
  pairs_->horizontalHeader()->setSectionResizeMode(QHeaderView::ResizeToContents);
  pairs_->verticalHeader()->setVisible(false);
  pairs_->setEditTriggers(QAbstractItemView::NoEditTriggers);
  pairs_->setSelectionBehavior(QAbstractItemView::SelectRows);
  pairs_->setMinimumHeight(90);
  layout->addWidget(pairs_, 1);
  auto* pairButtons = new QHBoxLayout;
  pickPair_ = new QPushButton("Pick pair", this);
  pickPair_->setCheckable(true);
  pickPair_->setToolTip("Click an event point (T, A+ or A-) in the view, then the model point it belongs on");
  auto* remove = new QPushButton("Remove", this);
  auto* fit = new QPushButton("Fit from pairs", this);
  pairButtons->addWidget(pickPair_);
  pairButtons->addWidget(remove);
  pairButtons->addWidget(fit);
  layout->addLayout(pairButtons);
  connect(pickPair_, &QPushButton::toggled, this, [this](bool on) {
    picking_ = on;
    pickedSource_.reset();
    emit pickedSourceChanged(std::nullopt);
    feedback_->status(on ? "Pick pair: click an event point" : "", on ? 0 : 1);
  });
  connect(remove, &QPushButton::clicked, this, [this] {
    const int row = pairs_->currentRow();
    if (row >= 0) doc_->removePair(static_cast<std::size_t>(row));
  });
  connect(fit, &QPushButton::clicked, this, [this] {
    feedback_->guard("Cannot fit from these pairs", [this] {
      const PairFit f = doc_->fitFromPairs();
      feedback_->status(QString("Fitted from %1 pairs: RMSE %2 mm").arg(doc_->pairs().size()).arg(f.rmse * 1000, 0, 'f', 2));
    });
  });

  // Numeric correction: a move in the model frame about the event cloud's centre.
  layout->addWidget(new QLabel("<b>Move the event cloud</b> (model frame)", this));
  auto* grid = new QGridLayout;
  const char* labels[6] = {"x mm", "y mm", "z mm", "rx deg", "ry deg", "rz deg"};
  for (int i = 0; i < 6; ++i) {
    nudge_[i] = new QDoubleSpinBox(this);
    nudge_[i]->setRange(i < 3 ? -500 : -180, i < 3 ? 500 : 180);
    nudge_[i]->setDecimals(i < 3 ? 1 : 2);
    nudge_[i]->setSingleStep(1);
    grid->addWidget(new QLabel(labels[i], this), i / 3 * 2, i % 3);
    grid->addWidget(nudge_[i], i / 3 * 2 + 1, i % 3);
  }
  layout->addLayout(grid);
  auto* apply = new QPushButton("Apply move", this);
  connect(apply, &QPushButton::clicked, this, &RegistrationPanel::applyNudge);
  auto* gizmo = new QPushButton("Gizmo", this);
  gizmo->setCheckable(true);
  gizmo->setToolTip("A box round the event cloud in the view: drag a face to move along its "
                    "axis, the centre to move freely, an edge to turn; each drag is one undo step");
  connect(gizmo, &QPushButton::toggled, this, [this](bool on) { view_->setGizmoEnabled(on); });
  auto* moveButtons = new QHBoxLayout;
  moveButtons->addWidget(apply);
  moveButtons->addWidget(gizmo);
  layout->addLayout(moveButtons);

  for (auto signal : {&Document::registrationChanged, &Document::scoreChanged, &Document::staleChanged,
                      &Document::modelChanged, &Document::transformChanged, &Document::sessionChanged})
    connect(doc_, signal, this, &RegistrationPanel::refreshReport);
  connect(doc_, &Document::pairsChanged, this, &RegistrationPanel::refreshPairs);
  connect(doc_, &Document::transformChanged, this, &RegistrationPanel::refreshPairs);
  for (auto signal : {&Document::scoreChanged, &Document::sessionChanged}) {
    connect(doc_, signal, this, &RegistrationPanel::refreshHypotheses);
    connect(doc_, signal, this, &RegistrationPanel::refreshEvaluation);
  }
  for (auto signal : {&Document::nextTouchesChanged, &Document::sessionChanged})
    connect(doc_, signal, this, &RegistrationPanel::refreshNextTouches);
  refreshReport();
  refreshHypotheses();
  refreshNextTouches();
  refreshEvaluation();
}

QString RegistrationPanel::evaluationText() const { return evaluationText_->text(); }

void RegistrationPanel::refreshHypotheses() {
  const RegistrationResult* s = doc_->hasSession() ? doc_->transformScore() : nullptr;
  const DetectionResult* d = doc_->detection();
  const int n = s ? static_cast<int>(s->hypotheses.size()) : 0;
  hypotheses_->setRowCount(n);
  if (n > 0 && d) {
    const std::vector<Eigen::Vector3d> c = combinedEventCloud(d->clouds).points;
    for (int k = 0; k < n; ++k) {
      const PoseHypothesis& h = s->hypotheses[static_cast<std::size_t>(k)];
      // The first is the pose shown (the method's own choice); another may score lower within
      // the noise, which is why the result is not confident.
      hypotheses_->setItem(k, 0, cell(k == 0 ? QString("1 (shown)") : QString::number(k + 1)));
      hypotheses_->setItem(k, 1, cell(QString::number(std::sqrt(std::max(0.0, h.objective)) * 1000, 'f', 2)));
      hypotheses_->setItem(k, 2, cell(QString::number(std::sqrt(std::max(0.0, h.cost)) * 1000, 'f', 2)));
      hypotheses_->setItem(k, 3, cell(QString::number(h.inlierFraction * 100, 'f', 1)));
      const double moved = k == 0 ? 0.0 : displacement(c, s->hypotheses.front().transform, h.transform);
      hypotheses_->setItem(k, 4, cell(QString::number(moved * 1000, 'f', 1)));
    }
  }
  useHypothesis_->setEnabled(n > 1);
}

bool RegistrationPanel::useHypothesis(int row) {
  const RegistrationResult* s = doc_->transformScore();
  if (!s || row < 0 || row >= static_cast<int>(s->hypotheses.size())) return false;
  if (row == 0 && s->hypotheses.front().transform == doc_->transform()) return true;  // shown already
  doc_->setTransform(s->hypotheses[static_cast<std::size_t>(row)].transform,
                     QString("Choose hypothesis %1").arg(row + 1), "hypothesis");
  feedback_->status(QString("Hypothesis %1 applied; Undo takes it back").arg(row + 1), 5000);
  return true;
}

void RegistrationPanel::refreshNextTouches() {
  const std::vector<NextTouch>& touches = doc_->nextTouches();
  touches_->setRowCount(static_cast<int>(touches.size()));
  for (std::size_t i = 0; i < touches.size(); ++i) {
    const NextTouch& t = touches[i];
    const int row = static_cast<int>(i);
    touches_->setItem(row, 0, cell(QString::number(i + 1)));
    touches_->setItem(row, 1, new QTableWidgetItem(QString("%1, %2, %3")
                                                      .arg(t.modelPoint.x(), 0, 'f', 4)
                                                      .arg(t.modelPoint.y(), 0, 'f', 4)
                                                      .arg(t.modelPoint.z(), 0, 'f', 4)));
    touches_->setItem(row, 2, new QTableWidgetItem(QString::fromStdString(t.array)));
    // The separation of the hypotheses reads in mm; the information gain is a bare number.
    touches_->setItem(row, 3, cell(t.gainKind == "hypothesis_separation_m"
                                       ? QString("%1 mm apart").arg(t.gain * 1000, 0, 'f', 1)
                                       : QString::number(t.gain, 'g', 3)));
  }
  exportTouches_->setEnabled(!touches.empty());
}

void RegistrationPanel::refreshEvaluation() {
  const bool truth = doc_->hasSession() && doc_->session()->groundTruth && doc_->hasModel();
  evaluation_->setVisible(truth);
  if (!truth) return;
  if (const RegistrationEvaluation* e = doc_->evaluation())
    evaluationText_->setText(evaluationHtml(*e));
  else
    evaluationText_->setText("<i>computing ...</i>");
}

QString RegistrationPanel::reportText() const { return report_->text(); }
bool RegistrationPanel::reportIsStale() const { return stale_; }

void RegistrationPanel::refreshReport() {
  const bool model = doc_->hasSession() && doc_->hasModel();
  register_->setEnabled(model);
  refine_->setEnabled(model);
  stale_ = false;
  if (!doc_->hasSession()) {
    report_->setText("No session open.");
    return;
  }
  if (!model) {
    report_->setText("<b>No model.</b> Registration and density wait for the tool's model: "
                     "File &gt; Open Model.");
    return;
  }
  QString html;
  // The transform shown: how it was made and how well it fits, for the events and model shown.
  html += "<b>Transform shown</b>: " + originText(doc_->transformOrigin()).toHtmlEscaped() + "<br>";
  if (const RegistrationResult* s = doc_->transformScore())
    html += QString("fitness %1 m&sup2;, inlier RMSE %2 mm, inliers %3 %")
                .arg(s->fitness, 0, 'g', 3)
                .arg(s->inlierRmse * 1000, 0, 'f', 2)
                .arg(s->inlierFraction * 100, 0, 'f', 1);
  else
    html += "<i>fitness: computing ...</i>";
  if (const RegistrationResult* r = doc_->registration()) {
    stale_ = doc_->registrationStale();
    // What the last run reported, greyed when it ran on other events or another model.
    // How ICP stopped: "converged" only when its change fell below the epsilons; running out
    // of iterations or of correspondences is said, in amber, because the result may be unsettled.
    QString stopped = r->converged ? QString("converged") : QString("<b style='color:#b36b00'>not converged</b>");
    if (r->iterationCapHit)
      stopped += r->converged ? " (at the iteration cap)"
                              : " <span style='color:#b36b00'>(iteration cap hit: raise ICP iterations)</span>";
    if (r->icpNoCorrespondences)
      stopped += " <span style='color:#b36b00'>(final stage: too few correspondences; the coarser "
                 "stages' result is shown)</span>";
    QString run = QString("Last registration run: %1 ICP iterations, %2, %3 s")
                      .arg(r->icpIterations)
                      .arg(stopped)
                      .arg(r->seconds, 0, 'f', 2);
    if (!r->message.empty()) run += "<br><i>" + QString::fromStdString(r->message).toHtmlEscaped() + "</i>";
    if (stale_)
      html += "<br><span style='color:#888'>" + run +
              "</span><br><b style='color:#b36b00'>Out of date: the events or the model changed since; "
              "Register again.</b>";
    else
      html += "<br>" + run;
  }
  report_->setText(html);
}

void RegistrationPanel::refreshPairs() {
  const auto& pairs = doc_->pairs();
  pairs_->setRowCount(static_cast<int>(pairs.size()));
  const Eigen::Matrix4d& T = doc_->transform();
  auto fmt = [](const Eigen::Vector3d& v) {
    return QString("%1, %2, %3").arg(v.x(), 0, 'f', 4).arg(v.y(), 0, 'f', 4).arg(v.z(), 0, 'f', 4);
  };
  for (std::size_t i = 0; i < pairs.size(); ++i) {
    const int row = static_cast<int>(i);
    const double residual = ((T * pairs[i].source.homogeneous()).head<3>() - pairs[i].target).norm();
    pairs_->setItem(row, 0, new QTableWidgetItem(fmt(pairs[i].source)));
    pairs_->setItem(row, 1, new QTableWidgetItem(fmt(pairs[i].target)));
    pairs_->setItem(row, 2, new QTableWidgetItem(QString::number(residual * 1000, 'f', 2)));
  }
}

bool RegistrationPanel::takeClick(double x, double y) {
  const DetectionResult* d = doc_->detection();
  if (!picking_ || !d) return false;
  if (pickedSource_) {
    const auto index = view_->scene().pickModel(x, y);
    if (!index) {
      feedback_->status("Pick pair: no model point there; click on the model", 0);
      return true;
    }
    doc_->addPair({*pickedSource_, doc_->modelCloud().points[*index]});
    pickedSource_.reset();
    emit pickedSourceChanged(std::nullopt);
    pickPair_->setChecked(false);
    feedback_->status(QString("Pair added (%1 pairs)").arg(doc_->pairs().size()), 5000);
    return true;
  }
  const auto pick = view_->scene().pickEvent(x, y);
  if (!pick) return true;
  const std::vector<CloudPoint>& cloud = pick->layer == SceneLayer::T       ? d->clouds.tactile
                                         : pick->layer == SceneLayer::APlus ? d->clouds.positive
                                                                            : d->clouds.negative;
  if (pick->index >= cloud.size()) return true;
  const CloudPoint& p = cloud[pick->index];
  pickedSource_ = p.position;
  // The picked event point stays highlighted until its model point is picked.
  emit pickedSourceChanged((doc_->transform() * p.position.homogeneous()).head<3>());
  feedback_->status(QString("Pick pair: event point of trial %1; now click the model point").arg(p.trial), 0);
  return true;
}

void RegistrationPanel::applyNudge() {
  const DetectionResult* d = doc_->detection();
  if (!d) return;
  // About the centre of the event cloud as it sits on the model now.
  const PointCloud c = combinedEventCloud(d->clouds);
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const auto& p : c.points) centre += (doc_->transform() * p.homogeneous()).head<3>();
  if (!c.points.empty()) centre /= static_cast<double>(c.points.size());
  constexpr double kDeg = 3.14159265358979323846 / 180.0;
  const Eigen::Vector3d shift(nudge_[0]->value(), nudge_[1]->value(), nudge_[2]->value());
  const Eigen::Affine3d move = Eigen::Translation3d(centre + shift / 1000.0) *
                               Eigen::AngleAxisd(nudge_[5]->value() * kDeg, Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(nudge_[4]->value() * kDeg, Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(nudge_[3]->value() * kDeg, Eigen::Vector3d::UnitX()) *
                               Eigen::Translation3d(-centre);
  doc_->setTransform(move.matrix() * doc_->transform(), "Move event cloud", "manual");
  for (auto* n : nudge_) n->setValue(0);
}

}  // namespace actuate
