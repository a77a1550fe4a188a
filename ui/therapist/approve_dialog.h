#pragma once
// Signing a pattern off: the therapist's name, the date (now, shown) and a note; the
// pattern and the checksum that will be stored with the approval are shown before OK.
#include <QDialog>
#include <QString>

class QLineEdit;
class QPlainTextEdit;
class QPushButton;

namespace fes::ui {

class ApproveDialog : public QDialog {
  Q_OBJECT
 public:
  ApproveDialog(const QString& pattern_text, const QString& checksum, const QString& therapist,
                QWidget* parent = nullptr);
  [[nodiscard]] QString therapist() const;
  [[nodiscard]] QString note() const;
  // for tests and for the workspace's own defaults
  void setTherapist(const QString& name);
  void setNote(const QString& note);

 private:
  void updateOk();
  QLineEdit* name_ = nullptr;
  QPlainTextEdit* note_ = nullptr;
  QPushButton* ok_ = nullptr;
};

}  // namespace fes::ui
