#include "db/json_records.hpp"

#include <cmath>

namespace hilt::db {

using nlohmann::json;

json optional_number(const std::optional<double>& value) {
  if (!value || !std::isfinite(*value)) return nullptr;
  return *value;
}

json number_or_null(double value) {
  if (!std::isfinite(value)) return nullptr;
  return value;
}

json time_or_null(const std::string& utc) { return utc.empty() ? json(nullptr) : json(utc); }

json to_json(const RunSummary& r) {
  return json{{"id", r.id},
              {"start_utc", r.start_utc},
              {"end_utc", time_or_null(r.end_utc)},
              {"unit", r.unit_serial},
              {"unit_model", r.unit_model},
              {"station", r.station_name},
              {"procedure", r.procedure_name},
              {"procedure_version", r.procedure_version},
              {"operator", r.operator_name},
              {"status", to_string(r.status)},
              {"reason", r.reason},
              {"marginal", r.marginal()},
              {"verdicts",
               {{"pass", r.pass_count},
                {"fail", r.fail_count},
                {"none", r.none_count},
                {"marginal", r.marginal_count}}}};
}

json to_json(const Measurement& m) {
  return json{{"name", m.name},
              {"value", number_or_null(m.value)},
              {"unit", m.unit},
              {"low", optional_number(m.low)},
              {"high", optional_number(m.high)},
              {"expected", m.expected ? json(*m.expected) : json(nullptr)},
              {"std_error", optional_number(m.std_error)},
              {"marginal_low", optional_number(m.marginal_low)},
              {"marginal_high", optional_number(m.marginal_high)},
              {"verdict", to_string(m.verdict)}};
}

std::string dump_json(const json& j, int indent) {
  return j.dump(indent, ' ', false, json::error_handler_t::replace);
}

}  // namespace hilt::db
