#include "wizard/finetune_page.h"

#include <QHBoxLayout>
#include <QVBoxLayout>
#include <cmath>

#include "wizard/pattern_text.h"

namespace fes::ui {

FineTunePage::FineTunePage(WizardState& state, QWidget* parent) : WizardPage(state, parent) {
  setTitle(tr("Fine-tune the pattern"));
  setSubTitle(
      tr("The computer now learns from what your legs did in the ten sessions, "
         "without riding, and adjusts the pattern to you."));
  auto* layout = new QHBoxLayout(this);
  auto* left = new QVBoxLayout();
  start_ = new QPushButton(tr("&Start fine-tuning"), this);
  start_->setAccessibleName(tr("Start fine-tuning"));
  cancel_ = new QPushButton(tr("Cance&l"), this);
  cancel_->setAccessibleName(tr("Cancel fine-tuning"));
  cancel_->setEnabled(false);
  auto* buttons = new QHBoxLayout();
  buttons->addWidget(start_);
  buttons->addWidget(cancel_);
  bar_ = new QProgressBar(this);
  bar_->setRange(0, 1000);
  bar_->setAccessibleName(tr("Fine-tuning progress"));
  status_ = makeText({}, this);
  status_->setAccessibleName(tr("Fine-tuning status"));
  left->addLayout(buttons);
  left->addWidget(bar_);
  left->addWidget(status_);
  left->addStretch(1);
  dial_ = new PatternDialWidget(this);
  dial_->setAccessibleName(tr("Model-based and fine-tuned patterns"));
  layout->addLayout(left, 2);
  layout->addWidget(dial_, 3);
  applyControlSizes(this);
  connect(start_, &QPushButton::clicked, this, &FineTunePage::start);
  connect(cancel_, &QPushButton::clicked, this, [this] { state_.cancel(); });
  connect(state_.worker(), &StageWorker::progress, this,
          [this](double fraction, const QString& message) {
            if (state_.busyWith() != WorkKind::finetuning) return;
            bar_->setValue(static_cast<int>(std::lround(fraction * 1000)));
            if (!message.isEmpty()) bar_->setFormat(message);
          });
  connect(&state_, &WizardState::workFinished, this,
          [this](WorkKind kind, bool ok, bool cancelled, const QString& message) {
            if (kind != WorkKind::finetuning) return;
            cancel_->setEnabled(false);
            start_->setEnabled(!ok || cancelled);
            if (!ok) {
              status_->setText(tr("Fine-tuning failed: %1").arg(message));
            } else if (cancelled) {
              status_->setText(tr("Cancelled. Nothing was kept; you can start again."));
            } else {
              showResult();
            }
            emit completeChanged();
          });
}

void FineTunePage::initializePage() {
  const pipeline::PipelineResult r = state_.result();
  dial_->setPatterns({dialPattern(tr("model-based"), r.model_based)});
  if (state_.next().stage == project::StageId::finetuning) {
    bar_->setValue(0);
    bar_->setFormat("%p%");
    start_->setEnabled(!state_.busy());
    status_->setText(tr("This takes a few seconds to a minute."));
    focusLater(start_);
  } else {
    showResult();
  }
}

void FineTunePage::start() {
  start_->setEnabled(false);
  cancel_->setEnabled(true);
  cancel_->setFocus();
  status_->setText(tr("Fine-tuning..."));
  const auto run = *state_.run();
  state_.runOnWorker(WorkKind::finetuning, [run](StageWorker& w) { w.runFineTune(run); });
  emit completeChanged();
}

void FineTunePage::showResult() {
  const pipeline::PipelineResult r = state_.result();
  start_->setEnabled(false);
  bar_->setValue(1000);
  bar_->setFormat(tr("done"));
  dial_->setPatterns({dialPattern(tr("model-based"), r.model_based),
                      dialPattern(tr("fine-tuned"), r.fine_tuned.pattern, &r.fine_tuned)});
  status_->setText("<b>" + tr("Fine-tuned pattern:") + "</b><br>" +
                   patternText(r.fine_tuned.pattern).toHtmlEscaped().replace('\n', "<br>") +
                   "<br><br>" +
                   tr("Learned from %1 recorded steps of your %2 sessions. Next, both patterns "
                      "are ridden for comparison.")
                       .arg(r.transitions.size())
                       .arg(r.sessions.size()));
}

bool FineTunePage::isComplete() const {
  if (state_.busy()) return false;
  const auto stage = state_.next().stage;
  return stage == project::StageId::evaluation || stage == project::StageId::done;
}

}  // namespace fes::ui
