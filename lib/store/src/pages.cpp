// Paged reads for the API: bounded, ordered by their key, resumed by a cursor.

#include <limits>

#include "sqlite.hpp"
#include "store_impl.hpp"

namespace staracc::store {

std::vector<OrbitRecord> Store::orbits_page(std::optional<double> from, std::optional<double> to,
                                            std::optional<std::uint32_t> after, std::size_t limit) const {
  std::vector<OrbitRecord> out;
  auto s = sql::Statement::prepare(
      impl_->db,
      std::string("SELECT ") + kOrbitColumns +
          " FROM orbit WHERE start >= ?1 AND start < ?2 AND number > ?3 ORDER BY number LIMIT ?4");
  if (!s) return out;
  s.value().bind(1, from.value_or(-std::numeric_limits<double>::infinity()));
  s.value().bind(2, to.value_or(std::numeric_limits<double>::infinity()));
  s.value().bind(3, after ? std::int64_t{*after} : std::int64_t{-1});
  s.value().bind(4, static_cast<std::int64_t>(limit));
  while (true) {
    auto row = s.value().step();
    if (!row || !row.value()) break;
    out.push_back(orbit_of(s.value()));
  }
  return out;
}

std::vector<telemetry::AttitudeSample> Store::samples_page(const std::string& unit, std::optional<double> from,
                                                          std::optional<double> to, std::optional<double> after,
                                                          std::size_t limit) const {
  std::vector<telemetry::AttitudeSample> out;
  auto s = sql::Statement::prepare(
      impl_->db,
      "SELECT a.time, a.q0, a.q1, a.q2, a.q3, a.valid, a.mode FROM attitude_sample a "
      "JOIN unit u ON u.id = a.unit_id WHERE u.name = ?1 AND a.time >= ?2 AND a.time < ?3 AND a.time > ?4 "
      "ORDER BY a.time LIMIT ?5");
  if (!s) return out;
  const double inf = std::numeric_limits<double>::infinity();
  s.value().bind(1, unit);
  s.value().bind(2, from.value_or(-inf));
  s.value().bind(3, to.value_or(inf));
  s.value().bind(4, after.value_or(-inf));
  s.value().bind(5, static_cast<std::int64_t>(limit));
  while (true) {
    auto row = s.value().step();
    if (!row || !row.value()) break;
    const sql::Statement& r = s.value();
    telemetry::AttitudeSample a;
    a.time = r.column_double(0);
    a.q = {r.column_double(1), r.column_double(2), r.column_double(3), r.column_double(4)};
    a.valid = r.column_int(5) == 1;
    a.mode = static_cast<std::uint8_t>(r.column_int(6));
    out.push_back(a);
  }
  return out;
}

std::vector<std::pair<std::string, std::int64_t>> Store::units() const {
  std::vector<std::pair<std::string, std::int64_t>> out;
  auto s = sql::Statement::prepare(
      impl_->db,
      "SELECT u.name, (SELECT count(*) FROM attitude_sample a WHERE a.unit_id = u.id) FROM unit u ORDER BY u.id");
  if (!s) return out;
  while (true) {
    auto row = s.value().step();
    if (!row || !row.value()) break;
    out.emplace_back(s.value().column_text(0), s.value().column_int(1));
  }
  return out;
}

}  // namespace staracc::store
