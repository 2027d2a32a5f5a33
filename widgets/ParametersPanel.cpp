#include "widgets/ParametersPanel.h"

#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QKeyEvent>
#include <QKeySequence>
#include <QLabel>
#include <QPushButton>
#include <QScrollArea>
#include <QSlider>
#include <QSpinBox>
#include <QVBoxLayout>
#include <cmath>

namespace actuate {

namespace {
// Merge ids of parameter edits: kMergeBase, kMergeBase + 1, ..., a new one for each continuous
// edit of a field (see edited()).
constexpr int kMergeBase = 1000;
// The property that names the field of an editor or slider (for eventFilter()).
constexpr const char* kFieldProperty = "actuateParameter";
}  // namespace

ParametersPanel::ParametersPanel(QWidget* parent) : QWidget(parent), nextMergeId_(kMergeBase) {
  auto* outer = new QVBoxLayout(this);
  outer->setContentsMargins(0, 0, 0, 0);
  auto* scroll = new QScrollArea(this);
  scroll->setWidgetResizable(true);
  scroll->setFrameShape(QFrame::NoFrame);
  auto* inner = new QWidget(scroll);
  auto* layout = new QVBoxLayout(inner);
  auto group = [&](const QString& title) {
    auto* box = new QGroupBox(title, inner);
    auto* form = new QFormLayout(box);
    form->setFieldGrowthPolicy(QFormLayout::AllNonFixedFieldsGrow);
    layout->addWidget(box);
    return form;
  };

  QFormLayout* audio = group("Audio events (actuation)");
  addDouble(audio, "Audio sigma", 0.5, 10, 0.1, 2, [](PipelineParams& p) -> double& { return p.detection.audio.sigma; }, true);
  addInt(audio, "Audio k", -1, 4096, [](PipelineParams& p) -> int& { return p.detection.audio.k; }, "bins/3");
  addInt(audio, "Audio n", 1, 100, [](PipelineParams& p) -> int& { return p.detection.audio.n; });
  {
    // Which frames make an actuation event (docs/detection.md, "Short sounds"): the paper's n
    // consecutive ones, or the transient rule's n of m, for tools whose sound is a short click.
    const QString label = "Audio rule";
    const QString tip =
        "Paper: Audio n consecutive deviating frames (the paper's rule, the default). "
        "Transient: at least Transient n deviating frames within Transient m consecutive frames "
        "(default 1 of 1, a single frame; an m below n counts as n), for short actuation "
        "sounds such as a flashlight's click, which sound in fewer than 5 frames.";
    auto* box = new QComboBox(this);
    box->setObjectName(label);
    box->setToolTip(tip);
    box->addItem("Paper: n consecutive frames", static_cast<int>(AudioRule::Paper));
    box->addItem("Transient: n of m frames", static_cast<int>(AudioRule::Transient));
    audio->addRow(label, box);
    if (QWidget* name = audio->labelForField(box)) name->setToolTip(tip);
    bindings_.push_back({label, box, [box](const PipelineParams& p) {
                           box->setCurrentIndex(p.detection.audioRule == AudioRule::Transient ? 1 : 0);
                         }});
    connect(box, qOverload<int>(&QComboBox::currentIndexChanged), this, [this, label](int i) {
      if (updating_) return;
      params_.detection.audioRule = i == 1 ? AudioRule::Transient : AudioRule::Paper;
      enableRuleFields();
      emitEdit(label);
      endEdit(label);
    });
  }
  addInt(audio, "Transient n", 1, 100, [](PipelineParams& p) -> int& { return p.detection.transient.n; });
  addInt(audio, "Transient m", 1, 100, [](PipelineParams& p) -> int& { return p.detection.transient.m; });
  addDouble(audio, "Audio background s", 0.05, 10, 0.05, 2, [](PipelineParams& p) -> double& { return p.detection.audio.backgroundSeconds; });
  addBool(audio, "Audio one-sided", [](PipelineParams& p) -> bool& {
    // Stored as two-sided; the box reads the other way round (see emit/show below).
    return p.detection.audio.twoSided;
  });
  addDouble(audio, "Audio std floor dB", 0.01, 60, 0.1, 2,
            [](PipelineParams& p) -> double& { return p.detection.audio.stdFloor; }, false,
            "The audio background's standard-deviation floor, in dB (the spectrogram's unit): a "
            "band whose standard deviation over the background is lower is measured against "
            "this instead, so a near-constant band needs a change of sigma x floor dB to "
            "deviate. Default 0.5 dB.");
  addInt(audio, "Bins", 8, 2048, [](PipelineParams& p) -> int& { return p.detection.spectrogram.bins; });
  addDouble(audio, "Window s", 0.002, 0.5, 0.001, 4, [](PipelineParams& p) -> double& { return p.detection.spectrogram.frameSeconds; });
  addDouble(audio, "Hop s", 0.001, 0.5, 0.001, 4, [](PipelineParams& p) -> double& { return p.detection.spectrogram.hopSeconds; });

  QFormLayout* tactile = group("Tactile events (touch)");
  addDouble(tactile, "Tactile sigma", 0.5, 10, 0.1, 2, [](PipelineParams& p) -> double& { return p.detection.tactile.sigma; }, true);
  addInt(tactile, "Tactile k", -1, 1024, [](PipelineParams& p) -> int& { return p.detection.tactile.k; }, "cells/3");
  addInt(tactile, "Tactile n", 1, 100, [](PipelineParams& p) -> int& { return p.detection.tactile.n; });
  addDouble(tactile, "Tactile background s", 0.05, 10, 0.05, 2, [](PipelineParams& p) -> double& { return p.detection.tactile.backgroundSeconds; });
  addBool(tactile, "Tactile one-sided", [](PipelineParams& p) -> bool& { return p.detection.tactile.twoSided; });
  addDouble(tactile, "Tactile std floor raw units", 0.01, 10000, 0.1, 2,
            [](PipelineParams& p) -> double& { return p.detection.tactile.stdFloor; }, false,
            "The tactile background's standard-deviation floor, in the arrays' raw reading "
            "units: a cell whose standard deviation over the background is lower is measured "
            "against this instead, so a near-constant cell needs a change of sigma x floor "
            "units to deviate. Default 1.0.");

  QFormLayout* reg = group("Registration");
  addMethod(reg);
  addDouble(reg, "Normal radius m", 0.001, 0.5, 0.001, 3, [](PipelineParams& p) -> double& { return p.registration.normalRadius; });
  addDouble(reg, "Feature radius m", 0.002, 1.0, 0.001, 3, [](PipelineParams& p) -> double& { return p.registration.featureRadius; });
  addDouble(reg, "Model voxel m", 0, 0.1, 0.001, 3, [](PipelineParams& p) -> double& { return p.registration.modelVoxel; });
  addDouble(reg, "Min sample distance m", 0, 0.5, 0.001, 3, [](PipelineParams& p) -> double& { return p.registration.minSampleDistance; });
  addDouble(reg, "SAC max correspondence m", 0.001, 0.5, 0.001, 3, [](PipelineParams& p) -> double& { return p.registration.sacMaxCorrespondence; });
  addInt(reg, "SAC iterations", 1, 1000000, [](PipelineParams& p) -> int& { return p.registration.sacIterations; });
  addInt(reg, "SAC candidates", 1, 100, [](PipelineParams& p) -> int& { return p.registration.sacCandidates; });
  addDouble(reg, "ICP max correspondence m", 0.0005, 0.5, 0.0005, 4, [](PipelineParams& p) -> double& { return p.registration.icpMaxCorrespondence; });
  addInt(reg, "ICP iterations", 1, 10000, [](PipelineParams& p) -> int& { return p.registration.icpIterations; });
  addDouble(reg, "Seed spread deg", 0, 90, 1, 1, [](PipelineParams& p) -> double& { return p.registration.seedSpreadDeg; });
  addDouble(reg, "Max correction m", 0, 1, 0.005, 3, [](PipelineParams& p) -> double& { return p.registration.maxCorrectionTranslation; });
  addDouble(reg, "Max correction deg", 0, 180, 1, 1, [](PipelineParams& p) -> double& { return p.registration.maxCorrectionRotationDeg; });
  addDouble(reg, "Max tilt deg", 0, 180, 1, 1, [](PipelineParams& p) -> double& { return p.registration.maxTiltDeg; });
  addDouble(reg, "Pair sigma m", 0.0001, 0.1, 0.0005, 4, [](PipelineParams& p) -> double& { return p.registration.pairSigma; }, false,
            "Refine with ICP after picking point pairs keeps the pairs as constraints: each pair's "
            "residual counts as (residual / sigma)^2 against the contacts' fit. Smaller holds the "
            "pairs harder. Default 0.003 m.");
  addDouble(reg, "Pair tolerance m", 0.0001, 0.5, 0.001, 4, [](PipelineParams& p) -> double& { return p.registration.pairTolerance; }, false,
            "A refinement that leaves a point pair farther off than this, or than twice its "
            "residual at the start, is refused and the start is kept. Default 0.005 m.");
  {
    auto* seed = new QSpinBox(this);
    seed->setRange(0, 2147483647);
    seed->setObjectName("Random seed");
    watch(seed, "Random seed");
    connect(seed, &QAbstractSpinBox::editingFinished, this, [this] { endEdit("Random seed"); });
    reg->addRow("Random seed", seed);
    bindings_.push_back({"Random seed", seed, [seed](const PipelineParams& p) {
                           seed->setValue(static_cast<int>(p.registration.seed));
                         }});
    connect(seed, qOverload<int>(&QSpinBox::valueChanged), this, [this](int v) {
      if (updating_) return;
      params_.registration.seed = static_cast<std::uint64_t>(v);
      emitEdit("Random seed");
    });
  }

  QFormLayout* density = group("Density");
  addDouble(density, "Radius d m", 0.001, 1.0, 0.005, 3, [](PipelineParams& p) -> double& { return p.density.radius; }, true);
  addInt(density, "Min evidence", 1, 100000, [](PipelineParams& p) -> int& { return p.density.minEvidence; });
  addInt(density, "Peak min evidence", 1, 100000, [](PipelineParams& p) -> int& { return p.density.peakMinEvidence; });

  auto* reset = new QPushButton("Reset to paper defaults", inner);
  reset->setToolTip("the paper's audio rule, sigma 2.5, k = channels/3, n = 5, backgrounds 0.5 s / 1.0 s, std floors "
                    "0.5 dB / 1.0 raw unit, 256 bins, 26.6 ms window every 13.3 ms, d = 6 cm, "
                    "and the registration defaults");
  connect(reset, &QPushButton::clicked, this, [this] {
    params_ = PipelineParams{};
    setParams(params_);
    emit edited(params_, "Reset to paper defaults", -1);
  });
  layout->addWidget(reset);
  layout->addStretch(1);
  scroll->setWidget(inner);
  outer->addWidget(scroll);
  setParams(params_);
}

ParametersPanel::~ParametersPanel() {
  // QWidget deletes the editors after this class's members are gone, and an editor that loses
  // the focus on its way out still emits editingFinished and passes through the event filter:
  // neither may reach endEdit or mergeIds_ then (AddressSanitizer caught it).
  for (QObject* child : findChildren<QObject*>()) {
    child->removeEventFilter(this);
    QObject::disconnect(child, nullptr, this, nullptr);
  }
}

void ParametersPanel::addDouble(QFormLayout* form, const QString& label, double min, double max,
                                double step, int decimals,
                                std::function<double&(PipelineParams&)> field, bool slider,
                                const QString& toolTip) {
  auto* box = new QDoubleSpinBox(this);
  box->setRange(min, max);
  box->setSingleStep(step);
  box->setDecimals(decimals);
  box->setKeyboardTracking(false);  // typing "2.7" re-detects once, not for "2." first
  box->setObjectName(label);
  box->setToolTip(toolTip);
  watch(box, label);
  connect(box, &QAbstractSpinBox::editingFinished, this, [this, label] { endEdit(label); });
  QWidget* row = box;
  QSlider* s = nullptr;
  if (slider) {
    // A slider for the values researchers sweep; steps of `step`.
    row = new QWidget(this);
    auto* h = new QHBoxLayout(row);
    h->setContentsMargins(0, 0, 0, 0);
    s = new QSlider(Qt::Horizontal, row);
    s->setRange(static_cast<int>(std::lround(min / step)), static_cast<int>(std::lround(max / step)));
    s->setToolTip(toolTip);
    watch(s, label);
    // A drag is one edit; releasing the slider ends it.
    connect(s, &QSlider::sliderReleased, this, [this, label] { endEdit(label); });
    h->addWidget(s, 1);
    h->addWidget(box);
    connect(s, &QSlider::valueChanged, box, [box, step](int v) { box->setValue(v * step); });
    connect(box, qOverload<double>(&QDoubleSpinBox::valueChanged), s, [s, step](double v) {
      const QSignalBlocker block(s);
      s->setValue(static_cast<int>(std::lround(v / step)));
    });
  }
  form->addRow(label, row);
  if (QWidget* name = form->labelForField(row)) name->setToolTip(toolTip);
  bindings_.push_back({label, box, [box, s, field, step](const PipelineParams& p) {
                         double v = field(const_cast<PipelineParams&>(p));
                         box->setValue(v);
                         if (s) {
                           const QSignalBlocker block(s);
                           s->setValue(static_cast<int>(std::lround(v / step)));
                         }
                       }});
  connect(box, qOverload<double>(&QDoubleSpinBox::valueChanged), this, [this, field, label](double v) {
    if (updating_) return;
    field(params_) = v;
    emitEdit(label);
  });
}

void ParametersPanel::addInt(QFormLayout* form, const QString& label, int min, int max,
                             std::function<int&(PipelineParams&)> field, const QString& special) {
  auto* box = new QSpinBox(this);
  box->setRange(min, max);
  box->setKeyboardTracking(false);
  box->setObjectName(label);
  watch(box, label);
  connect(box, &QAbstractSpinBox::editingFinished, this, [this, label] { endEdit(label); });
  if (!special.isEmpty()) box->setSpecialValueText(special);  // shown at the minimum (-1: auto)
  form->addRow(label, box);
  bindings_.push_back({label, box, [box, field](const PipelineParams& p) {
                         box->setValue(field(const_cast<PipelineParams&>(p)));
                       }});
  connect(box, qOverload<int>(&QSpinBox::valueChanged), this, [this, field, label](int v) {
    if (updating_) return;
    field(params_) = v;
    emitEdit(label);
  });
}

void ParametersPanel::addBool(QFormLayout* form, const QString& label,
                              std::function<bool&(PipelineParams&)> twoSided) {
  auto* box = new QCheckBox(this);
  box->setObjectName(label);
  form->addRow(label, box);
  bindings_.push_back({label, box, [box, twoSided](const PipelineParams& p) {
                         box->setChecked(!twoSided(const_cast<PipelineParams&>(p)));
                       }});
  connect(box, &QCheckBox::toggled, this, [this, twoSided, label](bool oneSided) {
    if (updating_) return;
    twoSided(params_) = !oneSided;
    emitEdit(label);
    endEdit(label);  // each toggle is an undo step of its own
  });
}

void ParametersPanel::addMethod(QFormLayout* form) {
  auto* box = new QComboBox(this);
  box->setObjectName("Method");
  box->addItem("SAC-IA + ICP", static_cast<int>(RegistrationParams::Method::SacIaIcp));
  box->addItem("ICP only", static_cast<int>(RegistrationParams::Method::Icp));
  form->addRow("Method", box);
  bindings_.push_back({"Method", box, [box](const PipelineParams& p) {
                         box->setCurrentIndex(p.registration.method == RegistrationParams::Method::Icp ? 1 : 0);
                       }});
  connect(box, qOverload<int>(&QComboBox::currentIndexChanged), this, [this](int i) {
    if (updating_) return;
    params_.registration.method = i == 1 ? RegistrationParams::Method::Icp : RegistrationParams::Method::SacIaIcp;
    emitEdit("Method");
    endEdit("Method");
  });
}

void ParametersPanel::setParams(const PipelineParams& params) {
  updating_ = true;
  params_ = params;
  for (const auto& b : bindings_) {
    const QSignalBlocker block(b.editor);
    b.show(params_);
  }
  enableRuleFields();
  updating_ = false;
}

void ParametersPanel::enableRuleFields() {
  const bool transient = params_.detection.audioRule == AudioRule::Transient;
  if (QWidget* w = editor("Audio n")) w->setEnabled(!transient);
  if (QWidget* w = editor("Transient n")) w->setEnabled(transient);
  if (QWidget* w = editor("Transient m")) w->setEnabled(transient);
}

QWidget* ParametersPanel::editor(const QString& label) const {
  for (const auto& b : bindings_)
    if (b.label == label) return b.editor;
  return nullptr;
}

void ParametersPanel::emitEdit(const QString& what) {
  auto it = mergeIds_.find(what);
  if (it == mergeIds_.end()) it = mergeIds_.insert(what, nextMergeId_++);
  emit edited(params_, what, it.value());
}

void ParametersPanel::endEdit(const QString& what) { mergeIds_.remove(what); }

void ParametersPanel::watch(QWidget* w, const QString& label) {
  w->setProperty(kFieldProperty, label);
  w->installEventFilter(this);
}

bool ParametersPanel::eventFilter(QObject* watched, QEvent* event) {
  const QString field = watched->property(kFieldProperty).toString();
  switch (event->type()) {
    case QEvent::ShortcutOverride: {
      // A spin box hands Undo and Redo to its line edit, which takes them for its own text:
      // ignored here, they reach the window's Edit actions (the document's undo stack).
      auto* key = static_cast<QKeyEvent*>(event);
      if (key->matches(QKeySequence::Undo) || key->matches(QKeySequence::Redo)) {
        event->ignore();
        return true;
      }
      break;
    }
    case QEvent::MouseButtonRelease:
      // A spin box's arrow held, or a click or drag on a slider, ends with the release.
      endEdit(field);
      break;
    case QEvent::KeyRelease: {
      // An arrow or page key held steps with auto-repeated presses; its real release ends it.
      auto* key = static_cast<QKeyEvent*>(event);
      if (!key->isAutoRepeat()) endEdit(field);
      break;
    }
    default:
      break;
  }
  return QWidget::eventFilter(watched, event);
}

}  // namespace actuate
