#pragma once
// The step engine's records into the results database: each step, measurement and artifact is one
// committed transaction as it completes (a killed run keeps them all).
#include <map>
#include <string>

#include "db/results_store.hpp"
#include "procedures/engine.hpp"

namespace hilt::run {

class DbRecorder final : public procedures::Recorder {
 public:
  DbRecorder(db::ResultsStore& store, db::RunId run) : store_(store), run_(run) {}

  std::int64_t begin_step(int index, const std::string& name) override;
  void finish_step(std::int64_t step, StepStatus status, const std::string& message) override;
  void add_measurement(std::int64_t step, const procedures::Judged& judged) override;
  // An incomplete artifact row at once (size 0, no hash).
  void begin_artifact(ArtifactKind kind, const std::filesystem::path& path) override;
  // Records the file's size and sha256 as its writer hashed them (the capture is complete):
  // completes the row begun for the same path, or adds one.
  void add_artifact(ArtifactKind kind, const std::filesystem::path& path,
                    const FileDigest& digest) override;

 private:
  db::ResultsStore& store_;
  db::RunId run_;
  std::map<std::string, db::ArtifactId> begun_;  // absolute path -> incomplete row
};

}  // namespace hilt::run
