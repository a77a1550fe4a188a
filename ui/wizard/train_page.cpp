#include "wizard/train_page.h"

#include <QButtonGroup>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QVBoxLayout>
#include <cmath>

#include "wizard/pattern_text.h"

namespace fes::ui {

TrainPage::TrainPage(WizardState& state, QWidget* parent) : WizardPage(state, parent) {
  setTitle(tr("Learn a stimulation pattern"));
  setSubTitle(
      tr("The computer practises pedalling on your model, many short tries, and "
         "learns when in each turn of the crank each muscle should be stimulated."));
  auto* layout = new QHBoxLayout(this);
  auto* left = new QVBoxLayout();
  choices_ = new QWidget(this);
  auto* choices = new QVBoxLayout(choices_);
  choices->setContentsMargins(0, 0, 0, 0);
  auto* muscles = new QGroupBox(tr("Muscles to stimulate"), choices_);
  auto* ml = new QVBoxLayout(muscles);
  two_ = new QRadioButton(tr("&2: quadriceps and hamstrings"), muscles);
  three_ = new QRadioButton(tr("&3: quadriceps, hamstrings and gluteus maximus"), muscles);
  two_->setChecked(true);
  ml->addWidget(two_);
  ml->addWidget(three_);
  auto* purpose = new QGroupBox(tr("What the cycling is for"), choices_);
  auto* pl = new QVBoxLayout(purpose);
  speed_ = new QRadioButton(tr("Spee&d: pedal as fast as possible"), purpose);
  endurance_ = new QRadioButton(tr("&Endurance: pedal longer with less stimulation"), purpose);
  endurance_->setChecked(true);
  pl->addWidget(speed_);
  pl->addWidget(makeText(
      "<small>" + tr("Stimulates for longer in each turn. Faster, but the muscles tire sooner.") +
          "</small>",
      purpose));
  pl->addWidget(endurance_);
  pl->addWidget(makeText("<small>" +
                             tr("Every bit of stimulation has to earn its speed, so the "
                                "muscles rest more in each turn (the published method).") +
                             "</small>",
                         purpose));
  choices->addWidget(muscles);
  choices->addWidget(purpose);
  left->addWidget(choices_);
  auto* buttons = new QHBoxLayout();
  start_ = new QPushButton(tr("&Start learning"), this);
  start_->setAccessibleName(tr("Start learning the pattern"));
  cancel_ = new QPushButton(tr("Cance&l"), this);
  cancel_->setAccessibleName(tr("Cancel learning"));
  cancel_->setEnabled(false);
  buttons->addWidget(start_);
  buttons->addWidget(cancel_);
  left->addLayout(buttons);
  again_ = new QPushButton(tr("Start &over: learn again as a new run"), this);
  again_->setAccessibleName(tr("Start over: learn again as a new run"));
  again_->setToolTip(
      tr("This run's pattern is learned already. A new run learns again with the choices "
         "above; this run stays in the history."));
  again_->setVisible(false);
  left->addWidget(again_);
  bar_ = new QProgressBar(this);
  bar_->setRange(0, 1000);
  bar_->setAccessibleName(tr("Learning progress"));
  bar_->setTextVisible(true);
  eta_ = makeText({}, this);
  eta_->setAccessibleName(tr("Time left"));
  status_ = makeText({}, this);
  status_->setAccessibleName(tr("Learning status"));
  left->addWidget(bar_);
  left->addWidget(eta_);
  left->addWidget(status_);
  left->addStretch(1);
  auto* right = new QVBoxLayout();
  chart_ = new LearningCurveChart(this);
  chart_->setAccessibleName(tr("Learning curve"));
  auto* result_row = new QHBoxLayout();
  dial_ = new PatternDialWidget(this);
  dial_->setAccessibleName(tr("The learned pattern"));
  rig_ = new RigView(this);
  rig_->setAccessibleName(tr("Your model riding the learned pattern"));
  result_row->addWidget(dial_, 1);
  result_row->addWidget(rig_, 1);
  right->addWidget(chart_, 1);
  right->addLayout(result_row, 1);
  layout->addLayout(left, 2);
  layout->addLayout(right, 3);
  applyControlSizes(this);

  connect(start_, &QPushButton::clicked, this, &TrainPage::start);
  connect(again_, &QPushButton::clicked, this, [this] {
    starting_over_ = true;
    again_->setEnabled(false);
    choices_->setEnabled(true);
    start_->setEnabled(!state_.busy());
    status_->setText(
        tr("Choose, then start: a new run learns again; the current one stays in the history."));
    start_->setFocus();
  });
  connect(cancel_, &QPushButton::clicked, this, [this] {
    state_.cancel();
    status_->setText(tr("Cancelling..."));
  });
  connect(state_.worker(), &StageWorker::episode, this,
          [this](int episode, int max_episodes, double episode_return, double best) {
            chart_->addEpisode(episode, episode_return);
            if (std::isfinite(best) && best != best_shown_) {
              chart_->addTest(episode, best);
              best_shown_ = best;
            }
            const double fraction = max_episodes > 0 ? double(episode) / max_episodes : 0.0;
            bar_->setValue(static_cast<int>(std::lround(fraction * 1000)));
            bar_->setFormat(tr("try %1 of at most %2").arg(episode).arg(max_episodes));
            if (fraction > 0.02) {
              const double left_s =
                  static_cast<double>(clock_.elapsed()) / 1000.0 / fraction * (1.0 - fraction);
              eta_->setText(tr("About %1 min %2 s left at most (it stops early once it "
                               "stops improving).")
                                .arg(static_cast<int>(left_s) / 60)
                                .arg(static_cast<int>(left_s) % 60));
            }
          });
  connect(&state_, &WizardState::workFinished, this,
          [this](WorkKind kind, bool ok, bool cancelled, const QString& message) {
            if (kind != WorkKind::training) return;
            setRunning(false);
            if (!ok) {
              status_->setText(tr("Learning failed: %1").arg(message));
            } else if (cancelled) {
              status_->setText(tr("Cancelled. Nothing was kept; you can start again."));
            } else {
              showResult();
            }
            emit completeChanged();
          });
}

void TrainPage::setRunning(bool running) {
  start_->setEnabled(!running);
  again_->setVisible(false);
  cancel_->setEnabled(running);
  choices_->setEnabled(!running);
  if (running) cancel_->setFocus();
}

void TrainPage::initializePage() {
  starting_over_ = false;
  again_->setEnabled(true);
  if (const auto settings = state_.settings()) {
    (settings->options.muscles == 3 ? three_ : two_)->setChecked(true);
    (settings->options.beta < 0.5 ? speed_ : endurance_)->setChecked(true);
  }
  if (const auto setup = state_.setup()) rig_->setSetup(*setup);
  if (state_.next().stage == project::StageId::training) {
    status_->setText(
        tr("Choose, then start. On this computer learning takes a few minutes; "
           "you can cancel at any time."));
    choices_->setEnabled(true);
    start_->setEnabled(!state_.busy());
    focusLater(start_);
  } else {
    showResult();
  }
}

void TrainPage::cleanupPage() { rig_->setAnimating(false); }

void TrainPage::start() {
  auto settings = state_.settings();
  auto setup = state_.setup();
  if (!settings || !setup) return;
  const int muscles = three_->isChecked() ? 3 : 2;
  const double beta = betaFor(speed_->isChecked() ? Purpose::speed : Purpose::endurance);
  QString error;
  if (starting_over_) {
    // the user asked for a new run: it learns again (its model built again, ~ms); the
    // earlier run stays in the project's history with its rig and stimulation as a start
    project::RunSettings fresh = *settings;
    fresh.options.muscles = muscles;
    fresh.options.beta = beta;
    fresh.base_pattern_id.reset();  // the project's approved pattern now, if any
    fresh.base_approval_id.reset();
    if (!state_.startRun(*setup, fresh, &error)) {
      status_->setText(error);
      return;
    }
    starting_over_ = false;
    const auto model = project::modelStage(state_.project(), *state_.run());
    if (!model) {
      status_->setText(QString::fromStdString(model.error()));
      return;
    }
  } else if (settings->options.muscles != muscles || settings->options.beta != beta) {
    // the run's settings change until training has run: the same run learns with them
    project::RunSettings changed = *settings;
    changed.options.muscles = muscles;
    changed.options.beta = beta;
    if (!state_.updateSettings(changed, &error)) {
      status_->setText(error);
      return;
    }
  }
  chart_->clear();
  best_shown_ = -1e300;
  bar_->setValue(0);
  eta_->clear();
  status_->setText(tr("Learning..."));
  clock_.start();
  setRunning(true);
  const auto run = *state_.run();
  state_.runOnWorker(WorkKind::training, [run](StageWorker& w) { w.runTraining(run); });
  emit completeChanged();
}

void TrainPage::showResult() {
  const pipeline::PipelineResult r = state_.result();
  start_->setEnabled(false);
  choices_->setEnabled(false);
  again_->setVisible(true);
  again_->setEnabled(!state_.busy());
  bar_->setValue(1000);
  bar_->setFormat(tr("done"));
  eta_->clear();
  if (chart_->episodeCount() == 0) {
    for (size_t k = 0; k < r.training.episode_returns.size(); ++k) {
      chart_->addEpisode(static_cast<int>(k + 1), r.training.episode_returns[k]);
    }
    for (size_t k = 0; k < r.training.test_returns.size() && k < r.training.test_episodes.size();
         ++k) {
      chart_->addTest(r.training.test_episodes[k], r.training.test_returns[k]);
    }
    chart_->flush();
  }
  status_->setText("<b>" + tr("Your pattern is ready.") + "</b><br>" +
                   patternText(r.model_based).toHtmlEscaped().replace('\n', "<br>"));
  dial_->setPatterns({dialPattern(tr("model-based"), r.model_based, &r.training.extracted)});
  rig_->setPattern(r.model_based);
  rig_->setAnimating(true, 40.0);
}

bool TrainPage::isComplete() const {
  if (state_.busy()) return false;
  const auto stage = state_.next().stage;
  return stage != project::StageId::measure && stage != project::StageId::model &&
         stage != project::StageId::training;
}

}  // namespace fes::ui
