#include "wizard/compare_page.h"

#include <QDir>
#include <QFile>
#include <QGridLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QSignalBlocker>
#include <QVBoxLayout>
#include <cmath>

#include "plot/pattern_dial.h"
#include "wizard/pattern_text.h"
#include "wizard/report_pdf.h"
#include "wizard/start_check_text.h"

namespace fes::ui {
namespace {

QString labelText(const std::string& label) {
  if (label == "model_based") return QWizardPage::tr("model-based");
  if (label == "fine_tuned") return QWizardPage::tr("fine-tuned");
  if (label == "emg") return QWizardPage::tr("EMG-based");
  return QString::fromStdString(label);
}

// The box's caption: the angles while they fit on one line, else how many there are.
QString startCheckBoxText(int angles) {
  if (angles <= 3) {
    return QWizardPage::tr("Also ride the &start check from %1")
        .arg(anglesText(pipeline::checkStartAngles(angles)));
  }
  return QWizardPage::tr("Also ride the &start check from %1 crank angles").arg(angles);
}

bool writeFile(const QString& path, const QByteArray& bytes) {
  QFile f(path);
  return f.open(QIODevice::WriteOnly | QIODevice::Truncate) && f.write(bytes) == bytes.size();
}

}  // namespace

ComparePage::ComparePage(WizardState& state, QWidget* parent) : WizardPage(state, parent) {
  setTitle(tr("Compare and export"));
  setSubTitle(
      tr("Both patterns are ridden for the same time on a rested rider; the faster "
         "one is suggested, unless the fine-tuned one fails the start check. Your therapist "
         "approves the pattern you use."));
  auto* layout = new QHBoxLayout(this);
  auto* left = new QVBoxLayout();
  dial_ = new PatternDialWidget(this);
  dial_->setAccessibleName(tr("Model-based and fine-tuned patterns side by side"));
  chart_ = new CadenceChart(this);
  chart_->setAccessibleName(tr("Evaluation cadences"));
  left->addWidget(dial_, 3);
  left->addWidget(chart_, 2);
  auto* right = new QVBoxLayout();
  check_angles_ = pipeline::PipelineOptions{}.start_check_angles;
  start_check_ = new QCheckBox(startCheckBoxText(check_angles_), this);
  start_check_->setChecked(true);
  start_check_->setAccessibleName(tr("Also ride the start check"));
  evaluate_ = new QPushButton(tr("&Ride both patterns"), this);
  evaluate_->setAccessibleName(tr("Ride the evaluations of both patterns"));
  summary_ = makeText({}, this);
  summary_->setAccessibleName(tr("Comparison"));
  auto* export_box = new QGroupBox(tr("Export"), this);
  auto* eg = new QGridLayout(export_box);
  choice_ = new QComboBox(export_box);
  choice_->setAccessibleName(tr("Pattern to export"));
  auto* choice_label = new QLabel(tr("&Pattern"), export_box);
  choice_label->setBuddy(choice_);
  folder_ = new QLineEdit(export_box);
  folder_->setAccessibleName(tr("Export folder"));
  auto* folder_label = new QLabel(tr("F&older"), export_box);
  folder_label->setBuddy(folder_);
  json_ = new QPushButton(tr("Pattern (&JSON)"), export_box);
  svg_ = new QPushButton(tr("Dials (S&VG)"), export_box);
  png_ = new QPushButton(tr("Dials (PN&G)"), export_box);
  pdf_ = new QPushButton(tr("Report (P&DF)"), export_box);
  json_->setAccessibleName(tr("Export the chosen pattern as JSON"));
  svg_->setAccessibleName(tr("Export the dials as SVG"));
  png_->setAccessibleName(tr("Export the dials as PNG"));
  pdf_->setAccessibleName(tr("Export the printable report as PDF"));
  eg->addWidget(choice_label, 0, 0);
  eg->addWidget(choice_, 0, 1);
  eg->addWidget(folder_label, 1, 0);
  eg->addWidget(folder_, 1, 1);
  eg->addWidget(json_, 2, 0);
  eg->addWidget(svg_, 2, 1);
  eg->addWidget(png_, 3, 0);
  eg->addWidget(pdf_, 3, 1);
  written_ = makeText({}, this);
  written_->setAccessibleName(tr("Files written"));
  right->addWidget(start_check_);
  right->addWidget(evaluate_);
  right->addWidget(summary_);
  right->addWidget(export_box);
  right->addWidget(written_);
  right->addStretch(1);
  layout->addLayout(left, 3);
  layout->addLayout(right, 2);
  applyControlSizes(this);

  connect(evaluate_, &QPushButton::clicked, this, &ComparePage::evaluate);
  connect(start_check_, &QCheckBox::toggled, this, [this] {
    if (storeStartCheckChoice()) showResult();
  });
  connect(json_, &QPushButton::clicked, this, [this] { reportWritten({exportPattern()}); });
  connect(svg_, &QPushButton::clicked, this, [this] { reportWritten({exportSvg()}); });
  connect(png_, &QPushButton::clicked, this, [this] { reportWritten({exportPng()}); });
  connect(pdf_, &QPushButton::clicked, this, [this] { reportWritten({exportPdf()}); });
  connect(state_.worker(), &StageWorker::ride, this, [this](double t, double rpm, double) {
    if (riding_ == 0 || state_.busyWith() != WorkKind::evaluation) return;
    if (t + 1e-9 < last_t_) {
      trace_ = chart_->addTrace(tr("pattern %1").arg(++riding_));  // the next ride began
    }
    last_t_ = t;
    chart_->addPoint(trace_, t, rpm);
  });
  connect(&state_, &WizardState::workFinished, this,
          [this](WorkKind kind, bool ok, bool cancelled, const QString& message) {
            if (kind != WorkKind::evaluation) return;
            riding_ = 0;
            showResult();
            if (!ok || cancelled) {
              // after showResult, which would write over it, and before what to do next
              evaluate_->setEnabled(true);
              summary_->setText(
                  "<b>" +
                  (ok ? tr("Stopped; nothing was kept. Ride again when ready.")
                      : tr("The evaluation did not complete: %1").arg(message.toHtmlEscaped())) +
                  "</b><br>" + summary_->text());
            }
            emit completeChanged();
          });
}

void ComparePage::initializePage() {
  if (folder_->text().isEmpty()) {
    const QString rider = state_.riderName().isEmpty() ? "rider" : state_.riderName();
    folder_->setText(QDir(state_.options().projects_dir).filePath(rider + " export"));
  }
  showResult();
  if (evaluate_->isEnabled()) {
    focusLater(evaluate_);
  } else {
    focusLater(json_);
  }
}

void ComparePage::evaluate() {
  if (state_.next().stage != project::StageId::evaluation || !state_.rig()) return;
  if (state_.emergencyStopLatched()) {
    summary_->setText(tr("Release the emergency stop first."));
    return;
  }
  if (!storeStartCheckChoice()) return;  // the rides read the run's settings
  evaluate_->setEnabled(false);
  start_check_->setEnabled(false);
  chart_->clear();
  const auto settings = state_.settings();
  chart_->setTimeRange(settings ? settings->options.evaluation_s : 30.0);
  riding_ = 1;
  last_t_ = 0.0;
  trace_ = chart_->addTrace(tr("pattern 1"));
  summary_->setText(tr("Riding... EMERGENCY STOP: the red button, Space or Esc."));
  const auto run = *state_.run();
  auto rig = state_.rig();
  state_.runOnWorker(WorkKind::evaluation,
                     [run, rig](StageWorker& w) { w.runEvaluation(run, rig); });
}

void ComparePage::showResult() {
  const pipeline::PipelineResult r = state_.result();
  const auto stage = state_.next().stage;
  dial_->setPatterns({dialPattern(tr("model-based"), r.model_based, &r.training.extracted),
                      dialPattern(tr("fine-tuned"), r.fine_tuned.pattern, &r.fine_tuned)});
  choice_->clear();
  choice_->addItem(tr("model-based"), "model_based");
  choice_->addItem(tr("fine-tuned"), "fine_tuned");
  const bool choosing = stage == project::StageId::evaluation && !state_.busy();
  evaluate_->setEnabled(choosing);
  const auto settings = state_.settings();
  if (state_.run() != check_angles_run_) {
    check_angles_run_ = state_.run();
    check_angles_ = pipeline::PipelineOptions{}.start_check_angles;
  }
  if (settings && settings->options.start_check_angles > 0) {
    check_angles_ = settings->options.start_check_angles;
  }
  {
    const QSignalBlocker quiet(start_check_);  // the stored choice shown, not chosen again
    start_check_->setChecked(settings && settings->options.start_check_angles > 0);
  }
  start_check_->setText(startCheckBoxText(check_angles_));
  start_check_->setEnabled(choosing && settings);
  if (r.evaluations.empty()) {
    if (stage == project::StageId::evaluation) {
      QString text = tr("Ride each pattern for %1 s, with a rest before each so both are "
                        "compared on rested muscles.")
                         .arg(settings ? settings->options.evaluation_s : 30.0);
      if (settings && settings->options.start_check_angles > 0) {
        text +=
            " " +
            tr("Then the start check: both patterns for %1 s from %2, so a "
               "fine-tuned pattern that cannot get you going from where the "
               "model-based one does is not recommended.")
                .arg(settings->options.start_check_s)
                .arg(anglesText(pipeline::checkStartAngles(settings->options.start_check_angles)));
      } else if (settings) {
        text += " " + tr("Without the start check, a fine-tuned pattern that does not get you "
                         "going from another crank angle may be recommended.");
      }
      if (settings) {
        // a person rests for real before every ride: say how long the step takes
        const pipeline::PipelineOptions& o = settings->options;
        const int evaluations = o.emg_pattern ? 3 : 2;
        const int checks = 2 * o.start_check_angles;
        const double evaluation_min = evaluations * (o.evaluation_rest_s + o.evaluation_s) / 60.0;
        const double check_min = checks * (o.evaluation_rest_s + o.start_check_s) / 60.0;
        QString time =
            (checks > 0 ? tr("On a real rig that is %1 rides, each after a %2-min rest: about "
                             "%3 min, %4 of them for the start check. The virtual cyclist "
                             "rests at once.")
                        : tr("On a real rig that is %1 rides, each after a %2-min rest: about "
                             "%3 min. The virtual cyclist rests at once."))
                .arg(evaluations + checks)
                .arg(o.evaluation_rest_s / 60.0, 0, 'f', 0)
                .arg(std::lround(evaluation_min + check_min));
        if (checks > 0) time = time.arg(std::lround(check_min));
        text += " " + time;
      }
      summary_->setText(text);
    }
    return;
  }
  chart_->clear();
  double longest = 0.0;
  QStringList lines;
  for (const auto& e : r.evaluations) {
    const int trace = chart_->addTrace(labelText(e.label));
    for (const auto& s : e.recording.samples) {
      chart_->addPoint(trace, s.time_s, s.cadence_rpm);
      longest = std::max(longest, s.time_s);
    }
    lines << tr("%1: %2 RPM on average").arg(labelText(e.label)).arg(e.mean_rpm, 0, 'f', 1);
  }
  chart_->setTimeRange(longest);
  chart_->flush();
  if (const auto gain = pipeline::fineTuningGainPercent(r)) {
    lines << tr("Fine-tuning changed the cadence by %1 %.").arg(*gain, 0, 'f', 1);
  }
  if (r.start_check) {
    lines << startCheckForRider(*r.start_check);
  } else {
    lines << tr(
        "<b>Start check</b>: not ridden, so starts from other crank angles were not "
        "compared.");
  }
  if (const pipeline::Evaluation* best = pipeline::recommended(r)) {
    lines << "<b>" +
                 (r.start_check && r.start_check->prefers_fine_tuned
                      ? tr("Recommended: %1 (gets you going from more crank angles).")
                  : r.start_check ? tr("Recommended: %1 (rode fastest of the patterns the start "
                                       "check allows).")
                                  : tr("Recommended: %1 (rode fastest)."))
                     .arg(labelText(best->label)) +
                 "</b>";
    choice_->setCurrentIndex(choice_->findData(QString::fromStdString(best->label)));
  }
  summary_->setText(lines.join("<br>"));
}

bool ComparePage::storeStartCheckChoice() {
  const auto settings = state_.settings();
  if (!settings) return false;
  const int wanted = start_check_->isChecked() ? check_angles_ : 0;
  if (settings->options.start_check_angles == wanted) return true;
  project::RunSettings changed = *settings;
  changed.options.start_check_angles = wanted;
  QString error;
  if (state_.updateSettings(changed, &error)) return true;
  showResult();  // the box shows the stored choice again
  summary_->setText(tr("The start check choice could not be kept: %1").arg(error));
  return false;
}

bool ComparePage::ensureFolder(QString* dir) {
  *dir = folder_->text().trimmed();
  if (dir->isEmpty() || !QDir().mkpath(*dir)) {
    written_->setText(tr("The export folder cannot be created."));
    return false;
  }
  return true;
}

QString ComparePage::exportPattern() {
  QString dir;
  if (!ensureFolder(&dir)) return {};
  const pipeline::PipelineResult r = state_.result();
  const bool fine = choice_->currentData().toString() == "fine_tuned";
  Pattern p = fine ? r.fine_tuned.pattern : r.model_based;
  if (p.muscles.empty()) return {};
  p.name = fine ? "fine-tuned" : "model-based";
  const QString path =
      QDir(dir).filePath(fine ? "fine-tuned.pattern.json" : "model-based.pattern.json");
  return writeFile(path, QByteArray::fromStdString(toJson(p))) ? path : QString();
}

QString ComparePage::exportSvg() {
  QString dir;
  if (!ensureFolder(&dir)) return {};
  const QString path = QDir(dir).filePath("patterns.svg");
  const std::string svg = plot::patternDialSvg(dial_->patterns());
  return writeFile(path, QByteArray::fromStdString(svg)) ? path : QString();
}

QString ComparePage::exportPng() {
  QString dir;
  if (!ensureFolder(&dir)) return {};
  const QString path = QDir(dir).filePath("patterns.png");
  return dial_->grab().save(path, "PNG") ? path : QString();
}

QString ComparePage::exportPdf() {
  QString dir;
  if (!ensureFolder(&dir)) return {};
  ReportInput in;
  in.rider = state_.riderName();
  if (const auto setup = state_.setup()) in.setup = *setup;
  if (const auto settings = state_.settings()) {
    in.muscles = settings->options.muscles;
    in.beta = settings->options.beta;
  }
  if (auto rig = state_.rig()) in.rig = QString::fromStdString(rig->describe());
  in.result = state_.result();
  in.dials = dial_->grab().toImage();
  in.cadence = chart_->grab().toImage();
  const QString path = QDir(dir).filePath("report.pdf");
  QString error;
  return writeReportPdf(in, path, &error) ? path : QString();
}

QStringList ComparePage::exportAll() {
  QStringList files = {exportPattern(), exportSvg(), exportPng(), exportPdf()};
  reportWritten(files);
  if (files.contains(QString())) return {};
  return files;
}

void ComparePage::reportWritten(const QStringList& files) {
  QStringList lines;
  for (const QString& f : files) {
    lines << (f.isEmpty() ? tr("(a file could not be written)") : f.toHtmlEscaped());
  }
  written_->setText(tr("Written:") + "<br>" + lines.join("<br>"));
}

bool ComparePage::isComplete() const {
  return !state_.busy() && state_.next().stage == project::StageId::done;
}

}  // namespace fes::ui
