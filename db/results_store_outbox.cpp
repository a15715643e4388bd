// ResultsStore's side of fleet replication: the station's UUID, the outbox of runs the central
// server has not acknowledged, the acknowledgements, and the outcome of the last sync.
#include "db/results_store.hpp"
#include "db/results_store_impl.hpp"
#include "db/utc_time.hpp"

namespace hilt::db {

std::string ResultsStore::station_uuid() const {
  Lease q(impl_->cached("SELECT uuid FROM station_identity WHERE id = 1"));
  if (!q->step()) throw DbError("database " + path().string() + ": no station identity");
  return q->get_text(0);
}

std::vector<RunId> ResultsStore::outbox(std::size_t limit, RunId after) const {
  // The same terms as the partial index runs_fleet_pending, so SQLite walks that index only.
  Lease q(impl_->cached(
      "SELECT id FROM runs WHERE fleet_synced_utc IS NULL AND status <> 'running' AND id > ? "
      "ORDER BY id LIMIT ?"));
  q->bind(1, after).bind(2, static_cast<std::int64_t>(limit));
  std::vector<RunId> runs;
  while (q->step()) runs.push_back(q->get_int64(0));
  return runs;
}

Procedure ResultsStore::procedure_of(RunId run) const {
  Lease q(
      impl_->cached("SELECT p.name, p.version, p.sha256, p.text FROM runs r JOIN procedures p "
                    "ON p.id = r.procedure_id WHERE r.id = ?"));
  q->bind(1, run);
  if (!q->step())
    throw RunNotFound("database " + path().string() + ": no run " + std::to_string(run));
  return {q->get_text(0), q->get_text(1), q->get_text(2), q->get_text(3)};
}

void ResultsStore::acknowledge_synced(const std::vector<RunId>& runs,
                                      std::string_view acknowledged_utc) {
  if (runs.empty()) return;
  const std::string when = acknowledged_utc.empty() ? utc_now() : std::string(acknowledged_utc);
  sqlite::Transaction transaction(impl_->db);
  Lease q(impl_->cached("UPDATE runs SET fleet_synced_utc = ? WHERE id = ?"));
  for (const RunId run : runs) {
    q->bind(1, when).bind(2, run);
    q->run();
    q->reset();
  }
  transaction.commit();
}

void ResultsStore::record_sync_attempt(std::string_view target, std::string_view error,
                                       std::int64_t uploaded) {
  const std::string now = utc_now();
  if (error.empty()) {
    Lease q(impl_->cached(
        "UPDATE fleet_sync SET target = ?, last_attempt_utc = ?, last_success_utc = ?, "
        "last_uploaded = ? WHERE id = 1"));
    q->bind(1, target).bind(2, now).bind(3, now).bind(4, uploaded);
    q->run();
  } else {
    Lease q(
        impl_->cached("UPDATE fleet_sync SET target = ?, last_attempt_utc = ?, last_error = ?, "
                      "last_error_utc = ?, last_uploaded = ? WHERE id = 1"));
    q->bind(1, target).bind(2, now).bind(3, error).bind(4, now).bind(5, uploaded);
    q->run();
  }
}

FleetSyncStatus ResultsStore::fleet_sync_status() const {
  FleetSyncStatus status;
  status.station_uuid = station_uuid();
  {
    Lease q(
        impl_->cached("SELECT COUNT(*), MIN(start_utc) FROM runs "
                      "WHERE fleet_synced_utc IS NULL AND status <> 'running'"));
    q->step();
    status.pending = static_cast<std::size_t>(q->get_int64(0));
    status.oldest_pending_utc = q->get_text(1);
  }
  Lease q(impl_->cached(
      "SELECT target, last_attempt_utc, last_success_utc, last_error, last_error_utc, "
      "last_uploaded FROM fleet_sync WHERE id = 1"));
  if (q->step()) {
    status.target = q->get_text(0);
    status.last_attempt_utc = q->get_text(1);
    status.last_success_utc = q->get_text(2);
    status.last_error = q->get_text(3);
    status.last_error_utc = q->get_text(4);
    status.last_uploaded = q->get_int64(5);
  }
  return status;
}

}  // namespace hilt::db
