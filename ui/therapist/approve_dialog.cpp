#include "therapist/approve_dialog.h"

#include <QDateTime>
#include <QDialogButtonBox>
#include <QFormLayout>
#include <QLabel>
#include <QLineEdit>
#include <QPlainTextEdit>
#include <QPushButton>
#include <QVBoxLayout>

namespace fes::ui {

ApproveDialog::ApproveDialog(const QString& pattern_text, const QString& checksum,
                             const QString& therapist, QWidget* parent)
    : QDialog(parent) {
  setWindowTitle(tr("Approve pattern"));
  auto* layout = new QVBoxLayout(this);
  auto* intro = new QLabel(
      tr("The approved pattern is used for the rider's later sessions (wizard and headless "
         "runs). An approval is kept in the project for good; revoking it later keeps it in "
         "the history."),
      this);
  intro->setWordWrap(true);
  layout->addWidget(intro);
  auto* form = new QFormLayout;
  auto* pattern = new QLabel(pattern_text, this);
  pattern->setWordWrap(true);
  pattern->setTextInteractionFlags(Qt::TextSelectableByMouse);
  form->addRow(tr("Pattern:"), pattern);
  form->addRow(tr("Checksum (FNV-1a-64):"), new QLabel(checksum, this));
  form->addRow(
      tr("Date:"),
      new QLabel(QDateTime::currentDateTimeUtc().toString("yyyy-MM-dd HH:mm 'UTC'"), this));
  name_ = new QLineEdit(therapist, this);
  name_->setAccessibleName(tr("Therapist's name"));
  name_->setMinimumHeight(44);
  form->addRow(tr("&Therapist:"), name_);
  note_ = new QPlainTextEdit(this);
  note_->setAccessibleName(tr("Approval note"));
  note_->setPlaceholderText(tr("Why this pattern; electrode placement; what to watch"));
  note_->setTabChangesFocus(true);
  form->addRow(tr("&Note:"), note_);
  layout->addLayout(form);
  auto* buttons = new QDialogButtonBox(QDialogButtonBox::Ok | QDialogButtonBox::Cancel, this);
  ok_ = buttons->button(QDialogButtonBox::Ok);
  ok_->setText(tr("&Approve"));
  for (QAbstractButton* b : buttons->buttons()) b->setMinimumHeight(44);
  layout->addWidget(buttons);
  connect(buttons, &QDialogButtonBox::accepted, this, &QDialog::accept);
  connect(buttons, &QDialogButtonBox::rejected, this, &QDialog::reject);
  connect(name_, &QLineEdit::textChanged, this, &ApproveDialog::updateOk);
  updateOk();
  name_->setFocus();
}

QString ApproveDialog::therapist() const { return name_->text().trimmed(); }
QString ApproveDialog::note() const { return note_->toPlainText().trimmed(); }
void ApproveDialog::setTherapist(const QString& name) { name_->setText(name); }
void ApproveDialog::setNote(const QString& note) { note_->setPlainText(note); }
void ApproveDialog::updateOk() { ok_->setEnabled(!therapist().isEmpty()); }

}  // namespace fes::ui
