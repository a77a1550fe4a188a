#include "wizard/dds_wizard_rig.h"

#include <QCoreApplication>

namespace fes::ui {
namespace {

// a heartbeat older than this: the rig side's program has stopped (it beats at 10 Hz)
constexpr double kHeartbeatFresh_s = 1.0;

QString tr(const char* text) { return QCoreApplication::translate("fes::ui::RigPage", text); }

QString line(bool found, const QString& what) {
  return (found ? QStringLiteral("<span style='color:#1a7f37'>&#10004;</span> ")
                : QStringLiteral("<span style='color:#b3261e'>&#10008;</span> ")) +
         what;
}

}  // namespace

DdsDiscoveryStatus describeDiscovery(const devices::DdsDiscovery& d, int domain) {
  DdsDiscoveryStatus s;
  s.crank_sensor = d.crank_writers_alive > 0;
  s.stimulator = d.stimulators > 0 && d.stimulator_responding;
  s.heartbeat =
      !d.peer_role.empty() && d.heartbeat_age_s >= 0.0 && d.heartbeat_age_s < kHeartbeatFresh_s;
  const QString role = QString::fromStdString(d.peer_role);
  QStringList lines;
  lines << line(s.crank_sensor,
                s.crank_sensor
                    ? tr("Crank sensor found (%1 on the bus).").arg(d.crank_writers_alive)
                    : tr("No crank sensor."));
  lines << line(s.stimulator, s.stimulator ? tr("Stimulator found; it reports its status.")
                              : d.stimulators > 0
                                  ? tr("Stimulator connected, but it reports no status.")
                                  : tr("No stimulator."));
  lines << line(
      s.heartbeat,
      s.heartbeat ? tr("Heartbeat from %1, %2 s ago.").arg(role).arg(d.heartbeat_age_s, 0, 'f', 1)
      : role.isEmpty()
          ? tr("No heartbeat from the rig.")
          : tr("No heartbeat from %1 for %2 s.").arg(role).arg(d.heartbeat_age_s, 0, 'f', 0));
  s.text = lines.join("<br>");
  // the first thing to fix, as a person at home would check it
  if (!s.crank_sensor) {
    s.missing =
        tr("No crank sensor answers on domain %1: is the bike on and connected?").arg(domain);
  } else if (d.stimulators == 0) {
    s.missing = tr("No stimulator answers on domain %1: is the stimulator on, connected, and "
                   "its bridge program started?")
                    .arg(domain);
  } else if (!s.stimulator) {
    s.missing = tr("The stimulator answers but reports no status: switch it off and on again.");
  } else if (!s.heartbeat) {
    s.missing =
        tr("The devices answer but their program sends no heartbeat: restart the "
           "bike's or the stimulator's program.");
  }
  return s;
}

Result<std::unique_ptr<DdsWizardRig>> DdsWizardRig::open(const devices::DdsOptions& options,
                                                         const devices::SafetyLimits& limits) {
  auto rig = devices::DdsRig::open(options, limits);
  if (!rig) return Error{rig.error()};
  return std::unique_ptr<DdsWizardRig>(new DdsWizardRig(std::move(rig).value(), options));
}

DdsDiscoveryStatus DdsWizardRig::discoveryStatus() const {
  return describeDiscovery(rig_->discovery(), options_.domain);
}

}  // namespace fes::ui
