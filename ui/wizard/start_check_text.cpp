#include "wizard/start_check_text.h"

#include <QCoreApplication>
#include <QStringList>

namespace fes::ui {
namespace {

QString tr(const char* text) { return QCoreApplication::translate("fes::ui::StartCheck", text); }

}  // namespace

QString anglesText(const std::vector<double>& angles) {
  QStringList parts;
  for (const double a : angles) parts << QStringLiteral("%1°").arg(a, 0, 'f', 0);
  if (parts.size() < 2) return parts.join(QString());
  const QString last = parts.takeLast();
  return parts.join(QStringLiteral(", ")) + tr(" and ") + last;
}

QString startCheckTable(const pipeline::StartCheck& check, const QString& table_attributes) {
  QString text = QStringLiteral("<table %1><tr><th align=\"left\">").arg(table_attributes) +
                 tr("start") + QStringLiteral("</th><th align=\"right\">") + tr("model-based") +
                 QStringLiteral("</th><th align=\"right\">") + tr("fine-tuned") +
                 QStringLiteral("</th></tr>");
  auto cell = [](double rpm) {
    return pipeline::startsCycling(rpm) ? tr("%1 RPM").arg(rpm, 0, 'f', 1) : tr("did not start");
  };
  for (std::size_t k = 0; k < check.start_deg.size(); ++k) {
    text += QStringLiteral(
                "<tr><td>%1°</td><td align=\"right\">%2</td><td "
                "align=\"right\">%3</td></tr>")
                .arg(check.start_deg[k], 0, 'f', 0)
                .arg(cell(check.model_based_rpm[k]), cell(check.fine_tuned_rpm[k]));
  }
  return text + QStringLiteral("</table>");
}

QString startCheckForRider(const pipeline::StartCheck& check) {
  QString text =
      tr("<b>Start check</b> (%1-s rides from each angle):").arg(check.ride_s, 0, 'f', 0);
  text += startCheckTable(check, QStringLiteral("cellspacing=\"0\" cellpadding=\"2\""));
  switch (pipeline::startCheckVerdict(check)) {
    case pipeline::StartCheckVerdict::start_lost:
      return text + tr("The fine-tuned pattern did not get you going from %1, where the "
                       "model-based one did, so it is not recommended.")
                        .arg(anglesText(pipeline::newStartFailureAngles(check)));
    case pipeline::StartCheckVerdict::nobody_started:
      return text + tr("Neither pattern got you going in these rides.");
    case pipeline::StartCheckVerdict::start_rescued:
      return text + tr("The fine-tuned pattern got you going from %1, where the model-based one "
                       "did not, so it is recommended.")
                        .arg(anglesText(pipeline::rescuedStartAngles(check)));
    case pipeline::StartCheckVerdict::no_start_lost:
      break;
  }
  return text +
         tr("The fine-tuned pattern got you going from every angle the model-based one did.");
}

}  // namespace fes::ui
