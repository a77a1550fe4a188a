#include "therapist/therapist_export.h"

#include <QFile>
#include <QImage>
#include <QPainter>
#include <QPdfWriter>
#include <QSaveFile>
#include <QSvgRenderer>
#include <QTextDocument>
#include <nlohmann/json.hpp>

#include "approval/stimulation_settings.h"
#include "plot/pattern_dial.h"

namespace fes::ui {

namespace {

QString writeText(const QString& path, const std::string& text) {
  QSaveFile file(path);
  if (!file.open(QIODevice::WriteOnly)) {
    return QObject::tr("cannot write %1: %2").arg(path, file.errorString());
  }
  file.write(text.data(), static_cast<qint64>(text.size()));
  if (!file.commit()) return QObject::tr("cannot write %1: %2").arg(path, file.errorString());
  return {};
}

std::vector<plot::DialPattern> dialsOf(const std::vector<approval::PatternEntry>& patterns) {
  std::vector<plot::DialPattern> dials;
  for (const auto& e : patterns) {
    if (dials.size() >= 3) break;
    std::string label = patternLabel(e).toStdString();
    if (e.approved) label += " (approved)";
    dials.push_back({label, e.stored.record.pattern, {}});
  }
  return dials;
}

QImage renderSvg(const std::string& svg, int width_px) {
  QSvgRenderer renderer(QByteArray::fromStdString(svg));
  const QSizeF size = renderer.defaultSize();
  const int height =
      size.width() > 0 ? static_cast<int>(width_px * size.height() / size.width()) : width_px;
  QImage image(width_px, std::max(1, height), QImage::Format_ARGB32);
  image.fill(Qt::white);
  QPainter painter(&image);
  renderer.render(&painter);
  return image;
}

QString escaped(const std::string& text) { return QString::fromStdString(text).toHtmlEscaped(); }

}  // namespace

std::string approvedPatternJson(const ProjectSnapshot& snapshot) {
  if (!snapshot.approved) return {};
  const approval::ApprovedPattern& a = *snapshot.approved;
  nlohmann::ordered_json j;
  j["format"] = "fescycle.approved-pattern/1";
  j["rider"] = snapshot.summary.rider_name;
  j["pattern_id"] = a.pattern.id;
  j["pattern"] = nlohmann::ordered_json::parse(toJson(a.pattern.record.pattern));
  for (const auto& e : snapshot.patterns) {
    if (e.stored.id != a.pattern.id) continue;
    j["origin"] = e.origin;
    j["parent_pattern_id"] = e.stored.record.parent_pattern_id
                                 ? nlohmann::ordered_json(*e.stored.record.parent_pattern_id)
                                 : nlohmann::ordered_json(nullptr);
    if (e.stimulation) {
      j["stimulation"] = nlohmann::ordered_json::parse(approval::toJson(*e.stimulation));
    }
  }
  nlohmann::ordered_json approval;
  approval["id"] = a.approval.id;
  approval["therapist"] = a.approval.record.therapist;
  approval["approved_at"] = a.approval.record.approved_at;
  approval["note"] = a.approval.record.note;
  approval["checksum_fnv1a64"] = a.approval.record.checksum;
  approval["checksum_ok"] = a.checksum_ok;
  j["approval"] = approval;
  return j.dump(2) + "\n";
}

QString exportApprovedPattern(const ProjectSnapshot& snapshot, const QString& path) {
  if (!snapshot.approved) return QObject::tr("no pattern of this rider is approved");
  return writeText(path, approvedPatternJson(snapshot));
}

QString exportDials(const std::vector<approval::PatternEntry>& patterns, const QString& path,
                    int png_width_px) {
  if (patterns.empty()) return QObject::tr("no pattern selected");
  plot::DialOptions options;
  options.columns = static_cast<int>(std::min<std::size_t>(patterns.size(), 3));
  const std::string svg = plot::patternDialSvg(dialsOf(patterns), options);
  if (path.endsWith(QStringLiteral(".svg"), Qt::CaseInsensitive)) return writeText(path, svg);
  const QImage image = renderSvg(svg, png_width_px);
  if (!image.save(path, "PNG")) return QObject::tr("cannot write %1").arg(path);
  return {};
}

QString exportHistoryCsv(const ProjectSnapshot& snapshot, const QString& path) {
  return writeText(path, approval::historyCsv(snapshot.history));
}

QString exportReportPdf(const ProjectSnapshot& snapshot,
                        const std::vector<approval::PatternEntry>& compared, const QString& path) {
  std::vector<approval::PatternEntry> shown;
  for (const auto& e : snapshot.patterns) {
    if (e.approved) shown.push_back(e);
  }
  for (const auto& e : compared) {
    if (shown.size() < 3 && !e.approved) shown.push_back(e);
  }
  QTextDocument doc;
  QString html;
  html += QObject::tr("<h1>FES Cycle — therapist's report</h1>");
  html += QObject::tr("<p><b>Rider:</b> %1<br><b>Project:</b> %2<br><b>Runs:</b> %3</p>")
              .arg(escaped(snapshot.summary.rider_name), escaped(snapshot.path))
              .arg(snapshot.summary.runs);
  if (snapshot.approved) {
    const auto& a = *snapshot.approved;
    html += QObject::tr(
                "<h2>Approved pattern</h2><p>Pattern #%1 “%2”, approved by <b>%3</b> on "
                "%4 UTC.<br>Note: %5<br>Checksum (FNV-1a-64 of the stored pattern): %6 "
                "(%7)</p>")
                .arg(a.pattern.id)
                .arg(escaped(a.pattern.record.pattern.name), escaped(a.approval.record.therapist),
                     shortTime(a.approval.record.approved_at), escaped(a.approval.record.note),
                     escaped(a.approval.record.checksum),
                     a.checksum_ok ? QObject::tr("matches") : QObject::tr("DOES NOT MATCH"));
  } else {
    html += QObject::tr("<h2>Approved pattern</h2><p>No pattern is approved.</p>");
  }
  if (!shown.empty()) {
    plot::DialOptions options;
    options.columns = static_cast<int>(shown.size());
    const QImage dials = renderSvg(plot::patternDialSvg(dialsOf(shown), options), 1400);
    doc.addResource(QTextDocument::ImageResource, QUrl(QStringLiteral("dials.png")), dials);
    html += QStringLiteral("<p><img src=\"dials.png\" width=\"600\"></p>");
  }
  html += QObject::tr(
      "<h2>Patterns</h2><table border=\"1\" cellpadding=\"3\" cellspacing=\"0\">"
      "<tr><th>#</th><th>origin</th><th>name</th><th>made (UTC)</th>"
      "<th>parent</th><th>approved</th></tr>");
  for (const auto& e : snapshot.patterns) {
    html += QStringLiteral(
                "<tr><td>%1</td><td>%2</td><td>%3</td><td>%4</td><td>%5</td><td>%6</td></tr>")
                .arg(e.stored.id)
                .arg(patternOriginText(e).toHtmlEscaped(), escaped(e.stored.record.pattern.name),
                     shortTime(e.stored.created_at),
                     e.stored.record.parent_pattern_id
                         ? QString::number(*e.stored.record.parent_pattern_id)
                         : QStringLiteral("—"),
                     e.approved ? QObject::tr("yes") : QString());
  }
  html += QStringLiteral("</table>");
  html += QObject::tr(
      "<h2>Sessions</h2><table border=\"1\" cellpadding=\"3\" cellspacing=\"0\">"
      "<tr><th>when (UTC)</th><th>session</th><th>pattern</th><th>mean RPM</th>"
      "<th>pedal distance m</th><th>dose mC</th><th>notes</th></tr>");
  for (const auto& h : snapshot.history) {
    QStringList notes;
    for (const auto& n : h.notes) notes << QString::fromStdString(n).toHtmlEscaped();
    html += QStringLiteral(
                "<tr><td>%1</td><td>%2</td><td>%3</td><td>%4</td><td>%5</td><td>%6</td>"
                "<td>%7</td></tr>")
                .arg(shortTime(h.created_at), escaped(h.label), QString::number(h.pattern_id),
                     h.mean_rpm ? QString::number(*h.mean_rpm, 'f', 1) : QStringLiteral("—"),
                     QString::number(h.pedal_distance_m, 'f', 1),
                     QString::number(h.charge_mC, 'f', 2), notes.join(QStringLiteral("; ")));
  }
  html += QStringLiteral("</table>");
  html += QObject::tr(
      "<p><small>Dose = electric charge delivered (current × pulse width × "
      "frequency × time over the six channels). Pedal distance = revolutions × "
      "2π × crank arm.</small></p>");
  doc.setHtml(html);
  QPdfWriter writer(path);
  writer.setPageSize(QPageSize(QPageSize::A4));
  writer.setResolution(150);
  writer.setTitle(QObject::tr("FES Cycle therapist's report"));
  doc.setPageSize(QSizeF(writer.width(), writer.height()));
  doc.print(&writer);
  if (!QFile::exists(path)) return QObject::tr("cannot write %1").arg(path);
  return {};
}

}  // namespace fes::ui
