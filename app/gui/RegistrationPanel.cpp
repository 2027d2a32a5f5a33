#include "app/gui/RegistrationPanel.h"

#include <QDoubleSpinBox>
#include <QGridLayout>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QIcon>
#include <QLabel>
#include <QPushButton>
#include <QTableWidget>
#include <QVBoxLayout>
#include <Eigen/Geometry>
#include <cmath>

#include "app/gui/Document.h"
#include "app/gui/Feedback.h"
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
  if (origin == "manual") return "a move by hand";
  return "nothing yet (the identity)";
}

}  // namespace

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
  refreshReport();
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
