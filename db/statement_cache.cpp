#include "db/statement_cache.hpp"

namespace hilt::db {

sqlite::Statement& StatementCache::operator()(std::string_view sql) {
  auto it = statements_.find(sql);
  if (it == statements_.end()) {
    it = statements_.emplace(std::string(sql), std::make_unique<sqlite::Statement>(db_, sql)).first;
  }
  return *it->second;
}

}  // namespace hilt::db
