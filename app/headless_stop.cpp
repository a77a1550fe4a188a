#include "headless_stop.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <optional>

#include "exit_codes.h"

namespace fes::app {
namespace {

std::string stageText(const project::NextStage& next) {
  std::string text = project::toString(next.stage);
  if (next.stage == project::StageId::session) {
    text.append(" ").append(std::to_string(next.session_ordinal));
  }
  return text;
}

std::string millis(double ms) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f", ms);
  return text;
}

// the newest stopped-early row of session `next` in the run, if the stage kept one
std::optional<store::StoredSession> keptSession(const project::RiderProject& project,
                                                store::RowId run, const project::NextStage& next) {
  if (next.stage != project::StageId::session) return std::nullopt;
  const store::Store& db = project.store();
  auto ids = db.sessionIds(run);
  if (!ids) return std::nullopt;
  for (auto it = ids->rbegin(); it != ids->rend(); ++it) {
    auto s = db.loadSession(*it);
    if (!s) return std::nullopt;
    if (s->record.ordinal == next.session_ordinal && !s->record.stopped_early.empty()) {
      return std::move(s).value();
    }
    if (s->record.stopped_early.empty()) return std::nullopt;  // an older run's row
  }
  return std::nullopt;
}

// "301 samples to 7.50 s kept in the project as stopped-early session id 14 (cause: SIGINT)"
std::string keptText(const std::optional<store::StoredSession>& kept,
                     const project::NextStage& next) {
  if (next.stage != project::StageId::session) return "nothing of it kept (it runs again whole)";
  if (!kept) return "nothing of it ridden, nothing kept";
  const auto& samples = kept->recording.samples;
  char text[160];
  std::snprintf(text, sizeof text,
                "%zu samples to %.2f s kept in the project as stopped-early session id %lld "
                "(cause: %s; not one of the run's sessions)",
                samples.size(), samples.empty() ? 0.0 : samples.back().time_s,
                static_cast<long long>(kept->id), kept->record.stopped_early.c_str());
  return text;
}

double largestCurrent_mA(const devices::SafetyLayer& layer) {
  double largest = 0.0;
  for (const auto& p : layer.lastSent().channels) largest = std::max(largest, p.current_mA);
  return largest;
}

}  // namespace

int reportInterruption(const InterruptStop& interrupt, const devices::SafetyLayer& layer,
                       const project::RiderProject& project, store::RowId run,
                       const project::NextStage& next) {
  const int signal = interrupt.signal();
  const auto stopped_at = interrupt.stoppedAt();
  const double stop_ms =
      std::chrono::duration<double, std::milli>(stopped_at - interrupt.receivedAt()).count();
  const std::string stage = stageText(next);
  std::cerr << "fescycle: " << signalName(signal) << ": all channels stopped " << millis(stop_ms)
            << " ms after the signal (largest current now " << largestCurrent_mA(layer) << " mA; "
            << layer.stopReason() << "); " << stage << " interrupted, "
            << keptText(keptSession(project, run, next), next)
            << "; completed stages are in the project: run the same command to continue from "
            << stage << "\n";
  const double exit_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - stopped_at)
          .count();
  std::cerr << "fescycle: exiting " << millis(exit_ms) << " ms after the stop\n";
  return exitCodeFor(signal);
}

int reportSafetyStop(const HeadlessRig& rig, const project::RiderProject& project, store::RowId run,
                     const project::NextStage& next, const std::string& error) {
  const devices::SafetyLayer& layer = rig.safety();
  const std::string stage = stageText(next);
  std::string timing;
  if (const auto t = rig.stopTiming()) {
    timing =
        "all channels off " + millis(t->onset_to_off_ms) + " ms after " + std::string(t->onset);
  } else {
    timing = "all channels off";
  }
  std::cerr << "fescycle: " << stage << " stopped by the safety layer: " << layer.stopReason()
            << "; " << timing << " (largest current now " << largestCurrent_mA(layer) << " mA); "
            << keptText(keptSession(project, run, next), next) << "\n";
  if (const std::string bus = rig.busState(); !bus.empty()) {
    std::cerr << "fescycle: the bus at the stop: " << bus << "\n";
  }
  std::cerr << "fescycle: " << error << ". Check the bike and the stimulator, then run the same "
            << "command to continue from " << stage << " (exit " << kExitSafetyStop << ")\n";
  return kExitSafetyStop;
}

}  // namespace fes::app
