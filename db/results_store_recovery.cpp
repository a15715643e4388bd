// ResultsStore's interrupted-run recovery: a run left `running` by a process that is gone is
// marked `interrupted`, with what its writer last committed (docs/database.md, "interrupted runs").
#include <filesystem>
#include <string>
#include <vector>

#include "core/sha256.hpp"
#include "db/results_store.hpp"
#include "db/results_store_impl.hpp"

namespace hilt::db {
namespace {

struct DeadWriterRun {
  RunId id;
  ProcessIdentity writer;
};

// A file the writer was still writing: what is on disk now is what there is.
struct PartialArtifact {
  ArtifactId id;
  std::int64_t size;
  std::string sha256;
};

std::vector<DeadWriterRun> runs_of_dead_writers(StatementCache& cached) {
  std::vector<DeadWriterRun> dead;
  Lease q(cached("SELECT id, host, pid, writer_token FROM runs WHERE status = 'running'"));
  while (q->step()) {
    DeadWriterRun run{q->get_int64(0), {q->get_text(1), q->get_int64(2), q->get_text(3)}};
    if (!is_alive(run.writer)) dead.push_back(std::move(run));
  }
  return dead;
}

// Size and sha256 of the run's incomplete artifacts; a file that is gone or unreadable is left
// out (its row keeps size 0 and no hash).
std::vector<PartialArtifact> hash_partial_artifacts(StatementCache& cached, RunId run) {
  std::vector<PartialArtifact> partial;
  Lease q(cached("SELECT id, path FROM artifacts WHERE run_id = ? AND complete = 0"));
  q->bind(1, run);
  while (q->step()) {
    const std::filesystem::path file = q->get_text(1);
    std::error_code ec;
    const auto size = std::filesystem::file_size(file, ec);
    if (ec) continue;
    try {
      partial.push_back({q->get_int64(0), static_cast<std::int64_t>(size), sha256_file_hex(file)});
    } catch (const std::exception&) {
    }
  }
  return partial;
}

void record_partial_artifacts(StatementCache& cached, const std::vector<PartialArtifact>& partial) {
  for (const PartialArtifact& p : partial) {
    Lease q(
        cached("UPDATE artifacts SET size_bytes = ?, sha256 = ? WHERE id = ? AND complete = 0"));
    q->bind(1, p.size).bind(2, p.sha256).bind(3, p.id);
    q->run();
  }
}

// The last thing the writer committed: a step's end or start, a measurement, an artifact, or the
// run's start. Nothing later is known to have happened.
std::string last_committed_utc(StatementCache& cached, RunId run) {
  Lease q(
      cached("SELECT MAX(t) FROM ("
             " SELECT start_utc AS t FROM runs WHERE id = ?1"
             " UNION ALL SELECT COALESCE(end_utc, start_utc) FROM steps WHERE run_id = ?1"
             " UNION ALL SELECT recorded_utc FROM measurements WHERE run_id = ?1"
             " UNION ALL SELECT recorded_utc FROM artifacts WHERE run_id = ?1)"));
  q->bind(1, run);
  q->step();
  return q->get_text(0);
}

// "last step 3 'estimate' (running)", or "no step committed".
std::string describe_last_step(StatementCache& cached, RunId run) {
  Lease q(
      cached("SELECT idx, name, status FROM steps WHERE run_id = ? ORDER BY idx DESC, id DESC "
             "LIMIT 1"));
  q->bind(1, run);
  if (!q->step()) return "no step committed";
  return "last step " + std::to_string(q->get_int(0)) + " '" + q->get_text(1) + "' (" +
         q->get_text(2) + ")";
}

void mark_running_steps_interrupted(StatementCache& cached, RunId run) {
  Lease q(
      cached("UPDATE steps SET status = 'interrupted', message = ? WHERE run_id = ? AND status = "
             "'running'"));
  q->bind(1, "interrupted: writer process gone before the step finished").bind(2, run);
  q->run();
}

// True when the run was still `running` (another connection may have recovered it first).
bool mark_run_interrupted(StatementCache& cached, const DeadWriterRun& run) {
  const std::string reason =
      "interrupted: writer process " + std::to_string(run.writer.pid) + " on " + run.writer.host +
      " is gone; " + describe_last_step(cached, run.id) + "; end time is its last committed record";
  const std::string end_utc = last_committed_utc(cached, run.id);
  mark_running_steps_interrupted(cached, run.id);
  Lease q(
      cached("UPDATE runs SET status = 'interrupted', end_utc = ?, reason = ? "
             "WHERE id = ? AND status = 'running'"));
  q->bind(1, end_utc).bind(2, reason).bind(3, run.id);
  q->run();
  return cached.db().changes() > 0;
}

}  // namespace

std::vector<RunId> ResultsStore::recover_interrupted_runs() {
  std::vector<RunId> marked;
  for (const DeadWriterRun& run : runs_of_dead_writers(impl_->cached)) {
    // Hashed before the transaction, which should not hold the write lock for that long.
    const std::vector<PartialArtifact> partial = hash_partial_artifacts(impl_->cached, run.id);
    sqlite::Transaction transaction(impl_->db);
    record_partial_artifacts(impl_->cached, partial);
    if (mark_run_interrupted(impl_->cached, run)) marked.push_back(run.id);
    transaction.commit();
  }
  return marked;
}

}  // namespace hilt::db
