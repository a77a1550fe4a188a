// The therapist's workspace (ui/therapist/) on a project `fescycle --headless` produced
// (reduced budget): compare three patterns with their difference readout; adjust one by a
// simulated drag, by keys and in the numeric fields, unlink the legs and mirror them
// (left to right, right to left), a ramp at the edges, undo, save it as a new pattern, ride it on
// the model, approve it; the database then holds the edit with its parent and the approval with
// name, time and checksum. Then a second `fescycle --headless` on that project (another process,
// writing) while the workspace keeps re-reading it: both without errors, and the new run's sessions
// vary the approved pattern, as its output and report.json say. Screenshots with
// FES_UI_SCREENSHOTS=DIR (light, dark, 150 % font).
#include <sqlite3.h>

#include <QApplication>
#include <QCheckBox>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QElapsedTimer>
#include <QFile>
#include <QMessageBox>
#include <QProcess>
#include <QPushButton>
#include <QSignalSpy>
#include <QTabWidget>
#include <QTableWidget>
#include <QtTest>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "approval/checksum.h"
#include "approval/pattern_edits.h"
#include "therapist/adjust_panel.h"
#include "therapist/history_panel.h"
#include "therapist/patterns_panel.h"
#include "therapist/therapist_export.h"
#include "therapist/therapist_window.h"
#include "widget_test_support.h"
#include "widgets/pattern_dial_widget.h"

using fes::MuscleGroup;
using fes::plot::DialEdge;
using fes::ui::PatternDialWidget;
using fes::ui::TherapistWindow;

namespace {

namespace fs = std::filesystem;

const QStringList kBudget = {"--headless", "--seed",           "1",  "--beta",
                             "0.1",        "--learners",       "1",  "--max-episodes",
                             "40",         "--finetune-steps", "10", "--evaluation-seconds",
                             "5",          "--no-png"};

// SQL through a connection of its own: what the database holds, as another program sees
// it (the first column of the first row, as text)
QString scalar(const QString& path, const QString& sql) {
  sqlite3* db = nullptr;
  QString value;
  if (sqlite3_open_v2(path.toUtf8().constData(), &db, SQLITE_OPEN_READONLY, nullptr) == SQLITE_OK) {
    sqlite3_stmt* statement = nullptr;
    if (sqlite3_prepare_v2(db, sql.toUtf8().constData(), -1, &statement, nullptr) == SQLITE_OK &&
        sqlite3_step(statement) == SQLITE_ROW) {
      value = QString::fromUtf8(reinterpret_cast<const char*>(sqlite3_column_text(statement, 0)));
    }
    sqlite3_finalize(statement);
  }
  sqlite3_close(db);
  return value;
}

std::string readAll(const QString& path) {
  QFile f(path);
  f.open(QIODevice::ReadOnly);
  return f.readAll().toStdString();
}

}  // namespace

class TestTherapistWorkspace : public QObject {
  Q_OBJECT

 private:
  QString dir_, db_;
  std::unique_ptr<TherapistWindow> w_;
  qint64 edited_id_ = 0;

  static double handleAngle(const PatternDialWidget& dial, MuscleGroup m, DialEdge e) {
    const auto* w = dial.patterns().front().pattern.window(m);
    return e == DialEdge::on ? w->on_deg : w->off_deg;
  }

 private slots:
  void initTestCase() {
    QElapsedTimer t;
    t.start();
    const fs::path dir =
        fs::temp_directory_path() /
        ("fes_therapist_workspace_" + std::to_string(QCoreApplication::applicationPid()));
    fs::remove_all(dir);
    dir_ = QString::fromStdString(dir.string());
    db_ = dir_ + QStringLiteral("/fescycle.db");
    QProcess headless;
    headless.start(QStringLiteral(FES_BIN), kBudget + QStringList{"--out", dir_});
    QVERIFY(headless.waitForFinished(300000));
    QCOMPARE(headless.exitCode(), 0);
    qInfo("first --headless run: %.1f s", static_cast<double>(t.elapsed()) / 1000.0);
    QVERIFY(QFile::exists(db_));
  }

  void opensTheProjectAndComparesThreePatterns() {
    w_ = std::make_unique<TherapistWindow>();
    w_->setCloseAnswerForTests(QMessageBox::Discard);
    w_->resize(1400, 900);
    w_->show();
    QVERIFY(w_->openProject(db_));
    const auto& s = *w_->snapshot();
    QVERIFY(s.patterns.size() >= 3);
    // ten sessions and the evaluations
    QCOMPARE(QString::number(s.history.size()),
             scalar(db_, QStringLiteral("SELECT count(*) FROM sessions")));
    QVERIFY(s.history.size() >= 11);
    QVERIFY(!s.approved);
    QCOMPARE(w_->riderList()->rowCount(), 1);
    QCOMPARE(w_->riderList()->item(0, 3)->text(), QStringLiteral("no"));
    // model-based, a session variant and the fine-tuned pattern side by side
    std::vector<fes::store::RowId> ids;
    for (const char* origin : {"model_based", "session_variant", "fine_tuned"}) {
      for (const auto& e : s.patterns) {
        if (e.origin == origin) {
          ids.push_back(e.stored.id);
          break;
        }
      }
    }
    QCOMPARE(ids.size(), std::size_t{3});
    w_->patternsPanel()->selectPatterns(ids);
    QCOMPARE(w_->patternsPanel()->dial()->dialCount(), 3);
    const QString diff = w_->patternsPanel()->differenceText();
    QVERIFY2(diff.contains(QStringLiteral("ON ")) && diff.contains(QStringLiteral("OFF ")),
             qPrintable(diff));
    QVERIFY2(diff.count(QStringLiteral(" against #")) == 2, qPrintable(diff));
    // the 30-s (here 5-s) evaluation cadence is shown where one exists
    bool cadence = false;
    for (const auto& e : s.patterns) cadence = cadence || e.rider_evaluation.has_value();
    QVERIFY(cadence);
  }

  void adjustsByDragKeysAndFields() {
    const auto& s = *w_->snapshot();
    fes::store::RowId model_based = 0;
    for (const auto& e : s.patterns) {
      if (e.origin == "model_based") model_based = e.stored.id;
    }
    QVERIFY(w_->adjustPattern(model_based));
    w_->tabs()->setCurrentWidget(w_->adjustPanel());
    QCoreApplication::processEvents();
    fes::ui::AdjustPanel* a = w_->adjustPanel();
    PatternDialWidget* dial = a->dial();
    QVERIFY(!a->isModified());
    const MuscleGroup m = dial->patterns().front().pattern.muscles.front().muscle;
    // drag the OFF handle 20° forward
    const double off0 = handleAngle(*dial, m, DialEdge::off);
    const auto handle = dial->handlePosition({m, DialEdge::off});
    QVERIFY(handle.has_value());
    const auto frame = dial->dialFrame(0);
    const double r = std::hypot(handle->x() - frame.centre.x, handle->y() - frame.centre.y);
    QTest::mousePress(dial, Qt::LeftButton, {}, handle->toPoint());
    for (double d = 2; d <= 20; d += 2) {
      QTest::mouseMove(dial, dial->pointAt(0, off0 + d, r).toPoint());
    }
    QTest::mouseRelease(dial, Qt::LeftButton, {}, dial->pointAt(0, off0 + 20, r).toPoint());
    const double off1 = a->pattern().window(m)->off_deg;
    QVERIFY2(std::abs(fes::approval::signedShiftDeg(off0, off1) - 20.0) <= 1.0,
             qPrintable(QStringLiteral("%1 -> %2").arg(off0).arg(off1)));
    QVERIFY(a->isModified());
    QCOMPARE(a->offField(m)->value(), off1);  // the numeric field follows the dial
    // keys: the ON handle 10° later (Shift+Right) and 1° back (Left)
    const double on0 = a->pattern().window(m)->on_deg;
    dial->setFocus();
    dial->selectHandle(PatternDialWidget::Handle{m, DialEdge::on});
    QTest::keyClick(dial, Qt::Key_Right, Qt::ShiftModifier);
    QTest::keyClick(dial, Qt::Key_Left);
    QCOMPARE(fes::approval::signedShiftDeg(on0, a->pattern().window(m)->on_deg), 9.0);
    // numeric fields: intensity 80 %, then undo it
    a->intensityField(m)->setValue(80.0);
    QCOMPARE(a->pattern().window(m)->intensity, 0.8);
    QVERIFY(a->canUndo());
    a->undo();
    QCOMPARE(a->pattern().window(m)->intensity, 1.0);
    a->intensityField(m)->setValue(90.0);
    // currents are bounded by the safety limits: 500 mA typed is 126 mA
    a->currentField(0)->setValue(500.0);
    QCOMPARE(a->stimulation().current_mA[0], 126.0);
    QVERIFY(fes::approval::checkSettings(a->stimulation(), a->bounds()).empty());
    // legs: linked, the dial has right-leg handles only and the left leg follows
    QVERIFY(a->pattern().linked());
    QVERIFY(a->linkedField()->isChecked());
    QVERIFY(!a->mirrorLeftToRightButton()->isEnabled());
    QVERIFY(!dial->handlePosition({m, DialEdge::on, fes::Leg::left}));
    const fes::Pattern linked = a->pattern();
    // unlink: nothing changes in the stimulation, the left track gets its own handles
    a->linkedField()->click();
    QVERIFY(!a->pattern().linked());
    QVERIFY(dial->handlePosition({m, DialEdge::on, fes::Leg::left}).has_value());
    // the left ON 5° later by keys on the left handle; the right leg stays
    dial->setFocus();
    dial->selectHandle(PatternDialWidget::Handle{m, DialEdge::on, fes::Leg::left});
    for (int k = 0; k < 5; ++k) QTest::keyClick(dial, Qt::Key_Right);
    QCOMPARE(fes::approval::signedShiftDeg(linked.window(m)->on_deg,
                                           a->pattern().window(fes::Leg::left, m)->on_deg),
             5.0);
    QCOMPARE(a->pattern().window(m)->on_deg, linked.window(m)->on_deg);
    // mirror the right leg to the left: linked again, as before
    a->mirrorRightToLeftButton()->click();
    QCOMPARE(a->pattern(), linked);
    // mirror the left leg to the right after giving it its own window in the fields
    a->linkedField()->click();
    a->legField()->setCurrentIndex(1);
    QCOMPARE(a->fieldLeg(), fes::Leg::left);
    a->offField(m)->setValue(fes::wrapDegrees(std::round(linked.window(m)->off_deg) - 8.0));
    const fes::StimulationWindow left = *a->pattern().window(fes::Leg::left, m);
    QCOMPARE(left.off_deg, fes::wrapDegrees(std::round(linked.window(m)->off_deg) - 8.0));
    QCOMPARE(a->pattern().window(m)->off_deg, linked.window(m)->off_deg);  // right stays
    a->mirrorLeftToRightButton()->click();
    QVERIFY(a->pattern().linked());
    QCOMPARE(a->pattern().window(m)->off_deg, left.off_deg);
    a->undo();  // back to the unlinked legs: the edit is saved with the left leg's own window
    QVERIFY(!a->pattern().linked());
    QCOMPARE(*a->pattern().window(fes::Leg::left, m), left);
    // a 10° edge ramp on the right leg, which the rides apply
    a->legField()->setCurrentIndex(0);
    a->rampField(m)->setValue(10.0);
    QCOMPARE(a->pattern().window(m)->ramp_deg, 10.0);
  }

  void savesRidesAndApproves() {
    w_->setTherapistName(QStringLiteral("Dr. Ada Lovelace"));
    fes::ui::AdjustPanel* a = w_->adjustPanel();
    const fes::store::RowId parent = a->parentId();
    const fes::Pattern edited = a->pattern();
    QString error;
    const auto id = w_->saveEdit(&error);
    QVERIFY2(id.has_value(), qPrintable(error));
    edited_id_ = *id;
    QVERIFY(!a->isModified());
    QCOMPARE(a->parentId(), *id);  // the adjust panel goes on from the saved edit
    QCOMPARE(
        scalar(db_,
               QStringLiteral("SELECT parent_pattern_id FROM patterns WHERE id = %1").arg(*id)),
        QString::number(parent));
    QCOMPARE(
        scalar(
            db_,
            QStringLiteral("SELECT therapist FROM pattern_edits WHERE pattern_id = %1").arg(*id)),
        QStringLiteral("Dr. Ada Lovelace"));
    // the stored edit is format /2: the left leg's own windows and the ramp
    const QString stored =
        scalar(db_, QStringLiteral("SELECT pattern_json FROM patterns WHERE id = %1").arg(*id));
    QVERIFY2(stored.contains(QStringLiteral("fescycle.pattern/2")) &&
                 stored.contains(QStringLiteral("left_muscles")) &&
                 stored.contains(QStringLiteral("ramp_deg")),
             qPrintable(stored));
    // ride it on the model (5 s here; 30 s from the button)
    QElapsedTimer t;
    t.start();
    QSignalSpy ridden(w_.get(), &TherapistWindow::rideFinished);
    w_->rideEditedOnModel(5.0);
    QVERIFY(ridden.wait(120000));
    qInfo("ride on the model (5 s): %.1f s wall, %.1f RPM",
          static_cast<double>(t.elapsed()) / 1000.0, ridden.first().at(0).toDouble());
    QCOMPARE(
        scalar(db_, QStringLiteral("SELECT count(*) FROM evaluations WHERE pattern_id = %1 AND "
                                   "rider_id IS NULL")
                        .arg(*id)),
        QStringLiteral("1"));
    // and on the run's virtual cyclist (5 s), stored as an evaluation on the rider
    QSignalSpy on_rider(w_.get(), &TherapistWindow::rideFinished);
    t.restart();
    w_->rideEditedOnRider(5.0);
    QVERIFY(on_rider.wait(120000));
    qInfo("ride on the virtual cyclist (5 s): %.1f s wall, %.1f RPM",
          static_cast<double>(t.elapsed()) / 1000.0, on_rider.first().at(0).toDouble());
    QVERIFY2(w_->lastError().isEmpty(), qPrintable(w_->lastError()));
    QCOMPARE(
        scalar(db_, QStringLiteral("SELECT count(*) FROM evaluations WHERE pattern_id = %1 AND "
                                   "rider_id IS NOT NULL AND pipeline_run_id IS NULL")
                        .arg(*id)),
        QStringLiteral("1"));
    bool shown = false;
    for (const auto& e : w_->snapshot()->patterns) {
      if (e.stored.id == *id) {
        shown = e.model_evaluation.has_value() && e.rider_evaluation.has_value();
      }
    }
    QVERIFY(shown);
    // approve it
    const auto approval = w_->approve(*id, QStringLiteral("Dr. Ada Lovelace"),
                                      QStringLiteral("smoother hamstrings"), &error);
    QVERIFY2(approval.has_value(), qPrintable(error));
    QCOMPARE(scalar(db_, QStringLiteral("SELECT therapist || '|' || note FROM pattern_approvals "
                                        "WHERE id = %1")
                             .arg(*approval)),
             QStringLiteral("Dr. Ada Lovelace|smoother hamstrings"));
    const QString stamp = scalar(
        db_,
        QStringLiteral("SELECT approved_at FROM pattern_approvals WHERE id = %1").arg(*approval));
    QVERIFY2(QDateTime::fromString(stamp, Qt::ISODateWithMs).isValid(), qPrintable(stamp));
    const QString json =
        scalar(db_, QStringLiteral("SELECT pattern_json FROM patterns WHERE id = %1").arg(*id));
    QCOMPARE(
        scalar(
            db_,
            QStringLiteral("SELECT checksum FROM pattern_approvals WHERE id = %1").arg(*approval)),
        QString::fromStdString(fes::approval::checksumHex(json.toStdString())));
    QVERIFY(w_->snapshot()->approved);
    QCOMPARE(w_->riderList()->item(0, 3)->text(), QStringLiteral("yes"));
    // exports
    const auto& snap = *w_->snapshot();
    QVERIFY(fes::ui::exportApprovedPattern(snap, dir_ + "/approved.json").isEmpty());
    const auto exported = nlohmann::json::parse(readAll(dir_ + "/approved.json"));
    QCOMPARE(exported["pattern_id"].get<qint64>(), *id);
    QCOMPARE(exported["approval"]["therapist"].get<std::string>(), std::string("Dr. Ada Lovelace"));
    QCOMPARE(exported["approval"]["checksum_ok"].get<bool>(), true);
    std::vector<fes::approval::PatternEntry> three(snap.patterns.begin(),
                                                   snap.patterns.begin() + 3);
    QVERIFY(fes::ui::exportDials(three, dir_ + "/dials.svg").isEmpty());
    QVERIFY(fes::ui::exportDials(three, dir_ + "/dials.png").isEmpty());
    QVERIFY(!QImage(dir_ + "/dials.png").isNull());
    QVERIFY(fes::ui::exportHistoryCsv(snap, dir_ + "/sessions.csv").isEmpty());
    const std::string csv = readAll(dir_ + "/sessions.csv");
    QCOMPARE(static_cast<std::size_t>(std::count(csv.begin(), csv.end(), '\n')),
             snap.history.size() + 1);
    QVERIFY(fes::ui::exportReportPdf(snap, three, dir_ + "/report.pdf").isEmpty());
    QVERIFY(readAll(dir_ + "/report.pdf").rfind("%PDF", 0) == 0);
    QVERIFY(w_->addSessionNote(snap.history.front().session_id,
                               QStringLiteral("skin: slight redness")));
    QCOMPARE(w_->snapshot()->history.front().notes.size(), std::size_t{1});
  }

  // Acceptance 2 and 4: another process writes the project while the workspace reads it.
  void aLaterHeadlessRunUsesTheApprovalWhileTheWorkspaceReads() {
    QElapsedTimer t;
    t.start();
    const int before = w_->refreshCount();
    QProcess headless;
    headless.start(QStringLiteral(FES_BIN), kBudget + QStringList{"--out", dir_});
    QVERIFY(headless.waitForStarted());
    int reads = 0;
    while (headless.state() != QProcess::NotRunning && t.elapsed() < 300000) {
      QTest::qWait(200);
      w_->refresh();  // besides the watcher: read as often as we can
      ++reads;
      QVERIFY2(w_->lastError().isEmpty(), qPrintable(w_->lastError()));
    }
    QCOMPARE(headless.exitStatus(), QProcess::NormalExit);
    const QString err = QString::fromUtf8(headless.readAllStandardError());
    const QString out = QString::fromUtf8(headless.readAllStandardOutput());
    QVERIFY2(headless.exitCode() == 0, qPrintable(err));
    qInfo(
        "second --headless run: %.1f s while the workspace read the project %d times "
        "(%d refreshes)",
        static_cast<double>(t.elapsed()) / 1000.0, reads, w_->refreshCount() - before);
    QVERIFY(reads > 5);
    QVERIFY2(err.contains(QStringLiteral("vary the approved pattern %1").arg(edited_id_)),
             qPrintable(err));
    QVERIFY2(out.contains(QStringLiteral("approved pattern:")), qPrintable(out));
    // and rode with the stimulation the therapist set for the edit (126 mA on channel 0)
    QVERIFY2(err.contains(QStringLiteral("with the therapist's stimulation (126/")),
             qPrintable(err));
    QCOMPARE(
        scalar(db_, QStringLiteral("SELECT json_extract(settings_json, "
                                   "'$.run.max_current_mA[0]') FROM pipeline_runs WHERE id = 2")),
        QStringLiteral("126.0"));
    const auto report = nlohmann::json::parse(readAll(dir_ + "/report.json"));
    QCOMPARE(report["approved_base"]["pattern_id"].get<qint64>(), edited_id_);
    QCOMPARE(report["approved_base"]["therapist"].get<std::string>(),
             std::string("Dr. Ada Lovelace"));
    // every session of run 2 rode the approved pattern or a variant made from it
    QCOMPARE(
        scalar(db_, QStringLiteral(
                        "SELECT count(*) FROM sessions s JOIN patterns p ON p.id = s.pattern_id "
                        "WHERE s.pipeline_run_id = 2 AND s.kind = 'adjustment' AND "
                        "(p.id = %1 OR p.parent_pattern_id = %1)")
                        .arg(edited_id_)),
        QStringLiteral("10"));
    w_->refresh();
    QCOMPARE(QString::number(w_->snapshot()->history.size()),
             scalar(db_, QStringLiteral("SELECT count(*) FROM sessions")));
    QVERIFY(w_->snapshot()->history.size() >= 22);
  }

  void screenshots() {
    if (fes::testing::screenshotDir().isEmpty()) QSKIP("FES_UI_SCREENSHOTS not set");
    const QString dir = fes::testing::screenshotDir();
    auto grab = [&](const QString& name) {
      QCoreApplication::sendPostedEvents();
      QCoreApplication::processEvents();
      QTest::qWait(100);
      w_->grab().save(dir + u'/' + name + QStringLiteral(".png"));
    };
    w_->resize(1400, 900);
    std::vector<fes::store::RowId> ids;
    for (const char* origin : {"model_based", "fine_tuned", "therapist"}) {
      for (const auto& e : w_->snapshot()->patterns) {
        if (e.origin == origin) {
          ids.push_back(e.stored.id);
          break;
        }
      }
    }
    w_->patternsPanel()->selectPatterns(ids);
    w_->tabs()->setCurrentWidget(w_->patternsPanel());
    grab(QStringLiteral("therapist-patterns-light"));
    // mid-edit: the quadriceps ON 10° earlier, not saved yet
    w_->tabs()->setCurrentWidget(w_->adjustPanel());
    PatternDialWidget* dial = w_->adjustPanel()->dial();
    dial->setFocus();
    dial->selectHandle(PatternDialWidget::Handle{MuscleGroup::quadriceps, DialEdge::on});
    QTest::keyClick(dial, Qt::Key_Left, Qt::ShiftModifier);
    grab(QStringLiteral("therapist-adjust-light"));
    w_->tabs()->setCurrentWidget(w_->historyPanel());
    w_->historyPanel()->selectSession(w_->snapshot()->history.back().session_id);
    grab(QStringLiteral("therapist-history-light"));
    w_->setPalette(fes::testing::darkPalette());
    w_->tabs()->setCurrentWidget(w_->patternsPanel());
    grab(QStringLiteral("therapist-patterns-dark"));
    w_->setPalette(QApplication::palette());
    QFont big = QApplication::font();
    big.setPointSizeF(big.pointSizeF() * 1.5);
    w_->setFont(big);
    w_->tabs()->setCurrentWidget(w_->adjustPanel());
    grab(QStringLiteral("therapist-adjust-font150"));
    w_->setFont(QApplication::font());
  }

  void cleanupTestCase() {
    if (w_) w_->close();
    w_.reset();
  }
};

QTEST_MAIN(TestTherapistWorkspace)
#include "test_therapist_workspace.moc"
