// The therapist's workspace engine (engine/approval/, schema 3): the FNV-1a-64 checksum
// against published vectors; approvals kept for ever (a second approval revokes the first,
// deleting or rewriting one is refused by the database itself); an edit is a new pattern
// with its parent; no edit, however random, leaves the safety limits (property test);
// session history: revolutions, pedal distance and the charge dose against hand-computed
// values; a new run varies the approved pattern, a run without one is stored as before.
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <numbers>
#include <random>

#include "../support/shipped_resources.h"
#include "approval/approval.h"
#include "approval/checksum.h"
#include "approval/pattern_edits.h"
#include "approval/session_history.h"
#include "approval/stimulation_settings.h"
#include "project/approved_base.h"
#include "project/stages.h"
#include "safety/safety_limits.h"
#include "safety/stimulation_bounds.h"

namespace {

using namespace fes;
namespace fs = std::filesystem;

std::string freshPath(const std::string& name) {
  const fs::path dir =
      fs::temp_directory_path() / ("fes_therapist_approval_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  fs::remove(dir / name);
  fs::remove(dir / (name + "-wal"));
  fs::remove(dir / (name + "-shm"));
  return (dir / name).string();
}

int rawExecute(const std::string& path, const std::string& sql) {
  sqlite3* db = nullptr;
  sqlite3_open(path.c_str(), &db);
  const int rc = sqlite3_exec(db, sql.c_str(), nullptr, nullptr, nullptr);
  sqlite3_close(db);
  return rc;
}

TEST(TherapistApproval, ChecksumIsFnv1a64) {
  EXPECT_EQ(approval::checksumHex(""), "cbf29ce484222325");
  EXPECT_EQ(approval::checksumHex("a"), "af63dc4c8601ec8c");
  EXPECT_EQ(approval::checksumHex("foobar"), "85944171f73967e8");
}

TEST(TherapistApproval, ApprovalsAreKeptAndOnlyRevoked) {
  const std::string path = freshPath("approvals.db");
  auto opened = store::Store::open(path);
  ASSERT_TRUE(opened) << opened.error();
  store::Store db = std::move(opened).value();
  const Pattern p = fes::testing::shippedDefaultPattern();
  const auto a = db.insertPattern({p, store::PatternOrigin::model_based, std::nullopt}).value();
  const auto b = db.insertPattern({p, store::PatternOrigin::fine_tuned, a}).value();

  EXPECT_FALSE(approval::approvePattern(db, a, "  ", "no name"));
  auto first = approval::approvePattern(db, a, "Dr. Ada Lovelace", "first");
  ASSERT_TRUE(first) << first.error();
  auto approved = approval::approvedPattern(db);
  ASSERT_TRUE(approved && approved.value());
  EXPECT_EQ(approved.value()->pattern.id, a);
  EXPECT_TRUE(approved.value()->checksum_ok);
  EXPECT_EQ(approved.value()->approval.record.checksum,
            approval::checksumHex(db.patternJson(a).value()));
  EXPECT_EQ(approved.value()->approval.record.approved_at.size(), 24u);  // ISO-8601 ms Z

  // a second active approval cannot exist next to the first
  EXPECT_FALSE(db.insertApproval({b, "X", "", std::string(16, '0'), ""}));
  auto second = approval::approvePattern(db, b, "Dr. Grace Hopper", "better cadence");
  ASSERT_TRUE(second) << second.error();
  const auto all = db.approvals().value();
  ASSERT_EQ(all.size(), 2u);
  EXPECT_FALSE(all[0].active());
  EXPECT_EQ(all[0].revoked_by.value_or(""), "Dr. Grace Hopper");
  EXPECT_TRUE(all[1].active());
  EXPECT_EQ(db.activeApproval().value()->record.pattern_id, b);

  // history is kept by the database itself
  EXPECT_NE(rawExecute(path, "DELETE FROM pattern_approvals"), SQLITE_OK);
  EXPECT_NE(rawExecute(path, "UPDATE pattern_approvals SET therapist = 'Y' WHERE id = 2"),
            SQLITE_OK);
  EXPECT_NE(rawExecute(path, "UPDATE pattern_approvals SET revoked_by = 'Z' WHERE id = 1"),
            SQLITE_OK);
  auto revoked = approval::revokeActiveApproval(db, "Dr. Grace Hopper", "skin redness");
  ASSERT_TRUE(revoked) << revoked.error();
  EXPECT_FALSE(approval::revokeActiveApproval(db, "Dr. Grace Hopper", "again"));
  EXPECT_FALSE(db.activeApproval().value());
  EXPECT_EQ(db.countRows("pattern_approvals").value(), 2);

  // a changed pattern row no longer matches its approval
  ASSERT_TRUE(approval::approvePattern(db, a, "Dr. Ada Lovelace", "again"));
  ASSERT_EQ(rawExecute(path,
                       "UPDATE patterns SET pattern_json = json_set(pattern_json, "
                       "'$.name', 'tampered') WHERE id = " +
                           std::to_string(a)),
            SQLITE_OK);
  EXPECT_FALSE(approval::approvedPattern(db).value()->checksum_ok);
}

TEST(TherapistApproval, EditIsANewPatternWithItsParent) {
  const std::string path = freshPath("edit.db");
  auto opened = store::Store::open(path);
  ASSERT_TRUE(opened) << opened.error();
  store::Store db = std::move(opened).value();
  const Pattern p = fes::testing::shippedDefaultPattern();
  const auto parent =
      db.insertPattern({p, store::PatternOrigin::model_based, std::nullopt}).value();
  approval::TherapistEdit edit;
  edit.pattern = approval::rotateWindow(p, p.muscles.front().muscle, 15.0);
  edit.pattern.name = "edited";
  edit.parent_id = parent;
  edit.therapist = "Dr. Ada Lovelace";
  edit.stimulation.current_mA[0] = 500.0;  // beyond every limit: stored clamped
  edit.stimulation.frequency_Hz = 3.0;
  const auto bounds = devices::stimulationBounds(devices::SafetyLimits{});
  auto id = approval::saveTherapistEdit(db, edit, bounds);
  ASSERT_TRUE(id) << id.error();
  const auto stored = db.loadPattern(id.value()).value();
  EXPECT_EQ(stored.record.parent_pattern_id, parent);
  EXPECT_EQ(stored.record.pattern, edit.pattern);
  EXPECT_EQ(db.loadPattern(parent).value().record.pattern, p);  // nothing overwritten
  const auto catalogue = approval::patternCatalogue(db).value();
  ASSERT_EQ(catalogue.size(), 2u);
  EXPECT_EQ(catalogue[1].origin, "therapist");
  EXPECT_EQ(catalogue[1].therapist, "Dr. Ada Lovelace");
  ASSERT_TRUE(catalogue[1].stimulation);
  EXPECT_EQ(catalogue[1].stimulation->current_mA[0], 126.0);
  EXPECT_EQ(catalogue[1].stimulation->frequency_Hz, 10.0);
  EXPECT_TRUE(approval::checkSettings(*catalogue[1].stimulation, bounds).empty());
}

// Acceptance 3: random edits (any sequence of window moves, intensities and settings,
// NaN and huge values included) never give a pattern that fails validation, nor settings
// outside the safety limits.
TEST(TherapistApproval, NoEditLeavesTheSafetyLimits) {
  std::mt19937_64 rng(20261217);
  devices::SafetyLimits limits;
  limits.max_current_mA = {90, 80, 70, 60, 50, 40};
  limits.max_pulse_width_us = 350;
  limits.min_frequency_Hz = 20;
  limits.max_frequency_Hz = 45;
  const auto bounds = devices::stimulationBounds(limits);
  std::uniform_real_distribution<double> wide(-2000.0, 2000.0);
  std::uniform_int_distribution<int> pick(0, 12);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  auto value = [&]() {
    switch (pick(rng)) {
      case 0:
        return nan;
      case 1:
        return inf;
      case 2:
        return -inf;
      case 3:
        return 0.0;
      default:
        return wide(rng);
    }
  };
  Pattern p = fes::testing::shippedDefaultPattern();
  approval::StimulationSettingsEdit s;
  for (int i = 0; i < 20000; ++i) {
    const auto muscle = static_cast<MuscleGroup>(pick(rng) % kMuscleGroupCount);
    const Leg leg = pick(rng) % 2 == 0 ? Leg::right : Leg::left;
    switch (pick(rng)) {
      case 0:
        p = approval::setWindow(p, muscle, value(), value());
        break;
      case 1:
        p = approval::moveEdge(p, muscle, plot::DialEdge::on, value());
        break;
      case 2:
        p = approval::moveEdge(p, muscle, plot::DialEdge::off, value());
        break;
      case 3:
        p = approval::rotateWindow(p, muscle, value());
        break;
      case 4:
        p = approval::setIntensity(p, muscle, value() / 1000.0);
        break;
      case 5:
        p = approval::removeWindow(p, muscle);
        break;
      case 6:
        s.current_mA[static_cast<std::size_t>(pick(rng) % 6)] = value();
        break;
      case 7:
        s.pulse_width_us = value();
        break;
      case 8:
        s.frequency_Hz = value();
        break;
      case 9:
        p = approval::setRamp(p, leg, muscle, value());
        break;
      case 10:
        p = approval::unlinkLegs(p);
        break;
      case 11:
        p = approval::mirrorLeg(p, leg);
        break;
      default:
        p = approval::moveEdge(p, leg, muscle, plot::DialEdge::on, value());
        break;
    }
    ASSERT_EQ(validatePattern(p, "edit"), "") << "after edit " << i;
    // what any ride sends: every intensity of both legs inside [0, 1]
    for (int m = 0; m < kMuscleGroupCount; ++m) {
      const double crank = wide(rng) / 100.0;
      for (const Leg l : {Leg::right, Leg::left}) {
        const double intensity = p.intensity(l, static_cast<MuscleGroup>(m), crank);
        ASSERT_TRUE(intensity >= 0.0 && intensity <= 1.0) << "after edit " << i;
      }
    }
    const auto clamped = approval::clampSettings(s, bounds);
    ASSERT_EQ(approval::checkSettings(clamped, bounds), "") << "after edit " << i;
    const auto run = approval::toRunSettings(clamped);
    for (std::size_t c = 0; c < run.max_current_mA.size(); ++c) {
      ASSERT_LE(run.max_current_mA[c], limits.max_current_mA[c]);
      ASSERT_GE(run.max_current_mA[c], 0.0);
    }
    ASSERT_LE(run.pulse_width_us, limits.max_pulse_width_us);
    ASSERT_GE(run.frequency_Hz, limits.min_frequency_Hz);
    ASSERT_LE(run.frequency_Hz, limits.max_frequency_Hz);
    // the stored JSON round-trips to the same, bounded settings
    const auto parsed = approval::parseStimulationSettings(approval::toJson(clamped), "t");
    ASSERT_TRUE(parsed);
    ASSERT_EQ(parsed.value(), clamped);
  }
}

TEST(TherapistApproval, DifferenceIsTheShortWayRound) {
  Pattern a{
      "a", {{MuscleGroup::quadriceps, 350, 60, 1.0}, {MuscleGroup::hamstrings, 100, 200, 1.0}}, ""};
  Pattern b{"b", {{MuscleGroup::quadriceps, 10, 50, 1.0}}, ""};
  const auto d = approval::difference(a, b);
  ASSERT_EQ(d.size(), 2u);
  EXPECT_DOUBLE_EQ(d[0].on_shift_deg, 20.0);
  EXPECT_DOUBLE_EQ(d[0].off_shift_deg, -10.0);
  EXPECT_FALSE(d[1].in_other);
  const auto lines = approval::differenceLines(a, b);
  EXPECT_EQ(lines[0], "quadriceps: ON +20°, OFF -10°");
  EXPECT_DOUBLE_EQ(approval::signedShiftDeg(10, 190), 180.0);
  EXPECT_DOUBLE_EQ(approval::signedShiftDeg(190, 10), 180.0);
}

// The dose and distance definitions of session_history.h, by hand: two samples of 25 ms;
// the first 50 % of right quadriceps at 100 mA, the second 100 % of left hamstrings at
// 80 mA; 300 us at 40 Hz = one pulse per sample: 50 mA x 300 us + 80 mA x 300 us = 39 uC.
// Unlinked legs, by hand: the left leg's window is its own (in left-crank angle), the
// right leg's edits leave it alone, and mirroring links them again from either leg.
TEST(TherapistApproval, UnlinkedLegsAreEditedAloneAndMirrored) {
  const double deg = std::numbers::pi / 180.0;
  Pattern linked{"p", {{MuscleGroup::quadriceps, 300, 60, 1.0}}, ""};
  // linked: the left quadriceps is ON where the right crank is at 120..240
  EXPECT_EQ(linked.leftIntensity(MuscleGroup::quadriceps, 130 * deg), 1.0);
  EXPECT_EQ(linked.leftIntensity(MuscleGroup::quadriceps, 250 * deg), 0.0);
  Pattern p = approval::unlinkLegs(linked);
  ASSERT_FALSE(p.linked());
  // unlinking alone changes no stimulation anywhere on the crank
  for (int a = 0; a < 360; ++a) {
    ASSERT_EQ(p.leftIntensity(MuscleGroup::quadriceps, a * deg),
              linked.leftIntensity(MuscleGroup::quadriceps, a * deg))
        << a;
  }
  // the left leg's ON 20 deg later: left ON at left-crank 320 = right crank 140
  p = approval::rotateWindow(p, Leg::left, MuscleGroup::quadriceps, 20.0);
  EXPECT_EQ(p.window(Leg::left, MuscleGroup::quadriceps)->on_deg, 320.0);
  EXPECT_EQ(p.window(MuscleGroup::quadriceps)->on_deg, 300.0);  // right untouched
  EXPECT_EQ(p.leftIntensity(MuscleGroup::quadriceps, 130 * deg), 0.0);
  EXPECT_EQ(p.leftIntensity(MuscleGroup::quadriceps, 150 * deg), 1.0);
  EXPECT_EQ(p.rightIntensity(MuscleGroup::quadriceps, 310 * deg), 1.0);
  const auto lines = approval::differenceLines(linked, p);
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[0], "right quadriceps: ON +0°, OFF +0°");
  EXPECT_EQ(lines[1], "left quadriceps: ON +20°, OFF +20°");
  // format /2 round-trips the left leg exactly
  const std::string json = toJson(p);
  EXPECT_NE(json.find("fescycle.pattern/2"), std::string::npos);
  auto back = parsePattern(json, "t");
  ASSERT_TRUE(back) << back.error();
  EXPECT_EQ(back.value(), p);
  // mirror the left leg to the right: both legs now have the left's window, linked
  const Pattern from_left = approval::mirrorLeg(p, Leg::left);
  EXPECT_TRUE(from_left.linked());
  EXPECT_EQ(from_left.window(MuscleGroup::quadriceps)->on_deg, 320.0);
  EXPECT_EQ(from_left.rightIntensity(MuscleGroup::quadriceps, 310 * deg), 0.0);
  const Pattern from_right = approval::mirrorLeg(p, Leg::right);
  EXPECT_EQ(from_right, linked);
  EXPECT_EQ(toJson(from_right), toJson(linked));  // back to format /1, byte for byte
  // a leg keeps at least one window
  EXPECT_EQ(approval::removeWindow(p, Leg::left, MuscleGroup::quadriceps), p);
}

TEST(TherapistApproval, HistoryDefinitionsByHand) {
  session::Recording r;
  r.sample_period_s = 0.025;
  session::RecordingSample s1, s2;
  s1.stimulation_right[0] = 0.5;
  s1.cadence_rpm = 60.0;
  s2.stimulation_left[1] = 1.0;
  s2.cadence_rpm = 60.0;
  r.samples = {s1, s2};
  session::StimulationSettings settings;
  settings.max_current_mA = {100, 100, 100, 100, 80, 100};
  settings.pulse_width_us = 300;
  settings.frequency_Hz = 40;
  EXPECT_NEAR(approval::chargeMilliCoulomb(r, settings), 0.039, 1e-12);
  EXPECT_NEAR(approval::revolutionsOf(r), 60.0 / 60.0 * 0.05, 1e-12);  // 1 rev/s for 50 ms
}

// A new run varies the approved pattern and keeps it in its settings; without an approval
// the stored settings carry no base (as before schema 3). The history and its CSV read the
// sessions back with their doses.
TEST(TherapistApproval, NewRunVariesTheApprovedPattern) {
  const std::string path = freshPath("run.fescycle");
  auto created = project::RiderProject::create(path, "Rider");
  ASSERT_TRUE(created) << created.error();
  project::RiderProject p = std::move(created).value();
  project::RunSettings settings;
  settings.options.muscles = 2;
  settings.label = "test";
  const fes::Setup setup = fes::testing::shippedDefaultSetup();
  const auto plain = project::measureStage(p, setup, settings);
  ASSERT_TRUE(plain) << plain.error();
  EXPECT_FALSE(p.runSettings(plain.value())->base_pattern_id);
  const auto json = p.store().loadPipelineRun(plain.value())->record.settings_json;
  EXPECT_EQ(json.find("base_pattern_id"), std::string::npos);

  Pattern approved{
      "approved",
      {{MuscleGroup::quadriceps, 300, 60, 0.8}, {MuscleGroup::hamstrings, 90, 180, 1.0}},
      ""};
  const auto id =
      p.store().insertPattern({approved, store::PatternOrigin::manual, std::nullopt}).value();
  ASSERT_TRUE(approval::approvePattern(p.store(), id, "Dr. Ada Lovelace", "ok"));
  const auto with_base = project::measureStage(p, setup, settings);
  ASSERT_TRUE(with_base) << with_base.error();
  EXPECT_EQ(p.runSettings(with_base.value())->base_pattern_id, id);
  auto text = project::runBaseText(p, with_base.value());
  ASSERT_TRUE(text);
  EXPECT_NE(text->find("Dr. Ada Lovelace"), std::string::npos) << text.value();

  // a 3-muscle approved pattern is not used by a 2-muscle run, and the message says why
  Pattern three = approved;
  three.muscles.push_back({MuscleGroup::gluteus_maximus, 120, 200, 1.0});
  const auto id3 = p.store().insertPattern({three, store::PatternOrigin::manual, id}).value();
  ASSERT_TRUE(approval::approvePattern(p.store(), id3, "Dr. Ada Lovelace", "3"));
  const auto base = project::approvedBase(p, settings);
  ASSERT_TRUE(base);
  EXPECT_FALSE(base->pattern_id);
  EXPECT_NE(base->message.find("NOT used"), std::string::npos);

  const auto history = approval::sessionHistory(p.store());
  ASSERT_TRUE(history) << history.error();
  EXPECT_TRUE(history->empty());
  EXPECT_EQ(approval::historyCsv(history.value()).substr(0, 11), "session_id,");
}

}  // namespace
