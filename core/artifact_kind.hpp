#pragma once
// The kinds of file a run records as artifacts, with their one text (the database's `kind`
// column). The engine names its captures, the report its page, and readers find them by these.
#include <string_view>

namespace hilt {

enum class ArtifactKind {
  kCapture,        // the unit's raw output before compensation
  kVerifyCapture,  // the same after compensation (the verify steps)
  kReport,         // the run's HTML report
};

// The database keeps the text, so that a file of another kind (one a later hilt writes) still
// reads: compare a record's kind with to_string(ArtifactKind::k...).
constexpr std::string_view to_string(ArtifactKind kind) noexcept {
  switch (kind) {
    case ArtifactKind::kCapture:
      return "capture";
    case ArtifactKind::kVerifyCapture:
      return "capture-verify";
    case ArtifactKind::kReport:
      return "report";
  }
  return "?";
}

}  // namespace hilt
