// SPDX-License-Identifier: Apache-2.0
// The 2 s series in blocks of columns: what a block holds comes back bit for bit, a
// merge stores each time once as the row tables' key did, a damaged block is an error,
// and a store of version 7 keeps every sample when its rows are packed.

#include "sample_blocks.hpp"

#include <gtest/gtest.h>

#include <unistd.h>
#include <bit>
#include <cmath>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "migrations.hpp"
#include "sql.hpp"
#include "staracc/mission/dictionary.hpp"
#include "staracc/store/store.hpp"
#include "test_store.hpp"

namespace staracc::store {
namespace {

using telemetry::AttitudeSample;
using telemetry::AuxSample;

AttitudeSample attitude_at(double t, double q0 = 0.5) {
  AttitudeSample a;
  a.time = t;
  a.q = {q0, -0.49999999627470970, std::nextafter(0.5, 1.0), 0.5};
  a.valid = std::fmod(t, 4) == 0;
  a.mode = static_cast<std::uint8_t>(static_cast<int>(t) % 7);
  return a;
}

AuxSample aux_at(double t) {
  AuxSample a;
  a.time = t;
  if (static_cast<int>(t) % 3 != 0) a.stars = telemetry::StarCounts{12, 9, -1};
  if (static_cast<int>(t) % 4 != 0) a.mount_temp_c = 21.0625 + t * 1e-9;
  a.detector_temp_c = -3.5;
  if (static_cast<int>(t) % 5 != 0) a.gray_dn = 1e-300;
  a.integration_ms = std::numeric_limits<double>::denorm_min();
  return a;
}

// Bit for bit, not only equal in value.
bool bits(double a, double b) {
  return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}
bool same(const AttitudeSample& a, const AttitudeSample& b) {
  return bits(a.time, b.time) && bits(a.q.q0, b.q.q0) && bits(a.q.q1, b.q.q1) &&
         bits(a.q.q2, b.q.q2) && bits(a.q.q3, b.q.q3) && a.valid == b.valid && a.mode == b.mode;
}
bool same(const AuxSample& a, const AuxSample& b) {
  auto stars = [](const AuxSample& s) {
    return s.stars ? std::vector<int>{s.stars->detected, s.stars->guide, s.stars->attitude}
                   : std::vector<int>{};
  };
  return a.time == b.time && stars(a) == stars(b) && a.mount_temp_c == b.mount_temp_c &&
         a.detector_temp_c == b.detector_temp_c && a.gray_dn == b.gray_dn &&
         a.integration_ms == b.integration_ms;
}

TEST(SampleBlocks, ABlockComesBackBitForBit) {
  blocks::Block<AttitudeSample> att;
  blocks::Block<AuxSample> aux;
  for (int i = 0; i < 512; ++i) {
    att.samples.push_back(attitude_at(1767225600.0 + 2 * i + 0.123456789));
    att.sources.push_back(i % 3);
    aux.samples.push_back(aux_at(1767225600.0 + 2 * i));
    aux.sources.push_back(7);
  }
  blocks::Block<AttitudeSample> att_back;
  blocks::Block<AuxSample> aux_back;
  ASSERT_TRUE(blocks::decode(blocks::encode(att), att_back).ok());
  ASSERT_TRUE(blocks::decode(blocks::encode(aux), aux_back).ok());
  ASSERT_EQ(att_back.samples.size(), 512U);
  ASSERT_EQ(aux_back.samples.size(), 512U);
  for (std::size_t i = 0; i < 512; ++i) {
    EXPECT_TRUE(same(att.samples[i], att_back.samples[i])) << i;
    EXPECT_TRUE(same(aux.samples[i], aux_back.samples[i])) << i;
  }
  EXPECT_EQ(att_back.sources, att.sources);
  EXPECT_EQ(aux_back.sources, aux.sources);
}

TEST(SampleBlocks, AppendKeepsTheSamplesOfTheIntervalOnly) {
  blocks::Block<AttitudeSample> b;
  for (int i = 0; i < 10; ++i) {
    b.samples.push_back(attitude_at(100.0 + i));
    b.sources.push_back(1);
  }
  const auto bytes = blocks::encode(b);
  std::vector<AttitudeSample> out{attitude_at(1.0)};  // what was there stays
  ASSERT_TRUE(blocks::append(bytes, 103.0, 106.0, out).ok());
  ASSERT_EQ(out.size(), 4U);
  EXPECT_EQ(out[1].time, 103.0);
  EXPECT_EQ(out[3].time, 105.0);
  const auto c = blocks::count_times(bytes, 104.5, 1e300);
  ASSERT_TRUE(c.ok());
  EXPECT_EQ(c.value().n, 5U);
  EXPECT_EQ(c.value().first, 105.0);
  EXPECT_EQ(blocks::count_times(bytes, 200.0, 300.0).value().n, 0U);
}

TEST(SampleBlocks, AMergeStoresEachTimeOnceAndTheFirstOfEqualTimes) {
  blocks::Block<AttitudeSample> b;
  std::vector<AttitudeSample> first{attitude_at(10, 0.1), attitude_at(14, 0.1)};
  auto c = blocks::merge<AttitudeSample>(b, first, 1);
  EXPECT_EQ(c.stored, 2U);
  EXPECT_EQ(c.duplicates, 0U);
  // 10 is stored already; 12 comes twice in the batch; 16 is new.
  std::vector<AttitudeSample> second{attitude_at(10, 0.2), attitude_at(12, 0.2),
                                     attitude_at(12, 0.3), attitude_at(16, 0.2)};
  c = blocks::merge<AttitudeSample>(b, second, 2);
  EXPECT_EQ(c.stored, 2U);
  EXPECT_EQ(c.duplicates, 2U);
  EXPECT_EQ(c.min_time, 12.0);
  EXPECT_EQ(c.max_time, 16.0);
  ASSERT_EQ(b.samples.size(), 4U);
  const double times[] = {10, 12, 14, 16};
  const double q0[] = {0.1, 0.2, 0.1, 0.2};  // the first received of each time
  const std::int64_t sources[] = {1, 2, 1, 2};
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(b.samples[i].time, times[i]);
    EXPECT_EQ(b.samples[i].q.q0, q0[i]);
    EXPECT_EQ(b.sources[i], sources[i]);
  }
  // The same batch again stores nothing.
  c = blocks::merge<AttitudeSample>(b, second, 3);
  EXPECT_EQ(c.stored, 0U);
  EXPECT_EQ(c.duplicates, 4U);
}

TEST(SampleBlocks, ADamagedBlockIsAnErrorNotARead) {
  blocks::Block<AttitudeSample> b;
  b.samples = {attitude_at(1), attitude_at(2)};
  b.sources = {1, 1};
  auto bytes = blocks::encode(b);
  std::vector<AttitudeSample> out;
  blocks::Block<AuxSample> aux;
  EXPECT_FALSE(blocks::decode(bytes, aux).ok());  // an attitude block is not aux
  auto shorter = bytes;
  shorter.pop_back();
  EXPECT_FALSE(blocks::append(shorter, 0, 10, out).ok());
  auto more = bytes;
  more[4] = 200;  // a count the bytes do not hold
  EXPECT_FALSE(blocks::append(more, 0, 10, out).ok());
  EXPECT_FALSE(blocks::count_times(std::vector<std::uint8_t>{1, 1}, 0, 10).ok());
  EXPECT_TRUE(out.empty());
}

TEST(SampleBlocks, BlockOfIsTheFloorAndClampsTheOpenEnds) {
  EXPECT_EQ(blocks::block_of(0), 0);
  EXPECT_EQ(blocks::block_of(1023.999), 0);
  EXPECT_EQ(blocks::block_of(1024), 1);
  EXPECT_EQ(blocks::block_of(-0.5), -1);
  EXPECT_LT(blocks::block_of(-1e300), blocks::block_of(-1e15));
  EXPECT_GT(blocks::block_of(1e300), blocks::block_of(1e15));
  EXPECT_EQ(blocks::block_of(std::numeric_limits<double>::quiet_NaN()), blocks::block_of(-1e300));
}

// A store as version 7 left it, with samples in the row tables.
void make_version_7_store(const std::string& path) {
  auto db = sql::Database::open(path).value();
  for (const Migration& m : migrations(sql::Dialect::kSqlite)) {
    if (std::atoi(m.name) > 7) break;
    ASSERT_TRUE(db.exec(m.sql).ok()) << m.name;
  }
  ASSERT_TRUE(db.exec("PRAGMA user_version = 7; "
                      "INSERT INTO unit (id, name) VALUES (1, 'APS'), (2, 'CCD'); "
                      "INSERT INTO ingest_source (id, name, kind, state, started_at) "
                      "VALUES (1, 'a.cadu', 'file', 'complete', '2026-12-18T00:00:00Z');")
                  .ok());
  auto att = sql::Statement::prepare(
      db, "INSERT INTO attitude_sample VALUES (?1, ?2, 0.5, -0.5, ?3, 0.5, 1, 2, 1)");
  auto aux = sql::Statement::prepare(
      db, "INSERT INTO aux_sample VALUES (?1, ?2, NULL, 5, 6, 7, 20.5, NULL, 100, NULL)");
  ASSERT_TRUE(att.ok() && aux.ok());
  ASSERT_TRUE(db.exec("BEGIN").ok());
  for (std::int64_t unit : {1, 2}) {
    for (int i = 0; i < 3000; ++i) {  // six blocks of each unit, the last one partly
      const double t = 1767225600.0 + 2.0 * i + 0.25 * static_cast<double>(unit);
      att.value().bind(1, unit);
      att.value().bind(2, t);
      att.value().bind(3, 0.5 + 1e-9 * i);
      ASSERT_TRUE(att.value().run().ok());
      aux.value().bind(1, unit);
      aux.value().bind(2, t);
      ASSERT_TRUE(aux.value().run().ok());
    }
  }
  ASSERT_TRUE(db.exec("COMMIT").ok());
}

TEST(SampleBlocks, OpeningAVersion7StorePacksEverySampleIntoBlocks) {
  if (testing::testing_postgres()) GTEST_SKIP() << "an upgrade of SQLite stores only";
  const auto dir =
      std::filesystem::temp_directory_path() / ("staracc-blocks-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "v7.db").string();
  make_version_7_store(path);
  {
    auto s = Store::open(path);
    ASSERT_TRUE(s.ok()) << s.error();
    EXPECT_GE(s.value().schema_version(), 8);
    const auto counts = s.value().table_counts().value();
    EXPECT_EQ(counts.at("attitude_sample"), 6000);
    EXPECT_EQ(counts.at("aux_sample"), 6000);
    const auto all = s.value().samples().load_interval(std::nullopt, std::nullopt);
    ASSERT_TRUE(all.ok()) << all.error();
    ASSERT_EQ(all.value().units.size(), 2U);
    for (const auto& unit : all.value().units) {
      ASSERT_EQ(unit.attitude.size(), 3000U) << unit.name;
      ASSERT_EQ(unit.aux.size(), 3000U) << unit.name;
      const double offset = unit.name == "APS" ? 0.25 : 0.5;
      for (std::size_t i = 0; i < unit.attitude.size(); ++i) {
        ASSERT_EQ(unit.attitude[i].time, 1767225600.0 + 2.0 * static_cast<double>(i) + offset);
        ASSERT_EQ(unit.attitude[i].q.q2, 0.5 + 1e-9 * static_cast<double>(i));
        ASSERT_TRUE(unit.attitude[i].valid);
        ASSERT_EQ(unit.attitude[i].mode, 2);
      }
      const AuxSample& a = unit.aux[1234];
      ASSERT_TRUE(a.stars.has_value());
      EXPECT_EQ(a.stars->attitude, 7);
      EXPECT_EQ(a.mount_temp_c, 20.5);
      EXPECT_FALSE(a.detector_temp_c.has_value());
      EXPECT_FALSE(a.gray_dn.has_value());
      EXPECT_EQ(a.integration_ms, 100.0);
    }
    // The row tables are gone.
    auto db = sql::Database::open(path).value();
    auto t = sql::Statement::prepare(
        db, "SELECT count(*) FROM sqlite_schema WHERE name IN ('attitude_sample', 'aux_sample')");
    ASSERT_TRUE(t.ok());
    EXPECT_EQ(t.value().first_row([](const sql::Statement& r) { return r.column_int(0); }).value(),
              0);
  }
  std::filesystem::remove_all(dir);
}

TEST(SampleBlocks, BatchesInAnyOrderReadBackSortedOnceAndPageAcrossBlocks) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("staracc-blocks-order-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const mission::MissionDictionary mission = mission::default_mission().value();
  {
    auto s = Store::open(testing::store_location(dir, "s.db")).value();
    auto w = s.samples().begin_ingest(mission, "a.cadu", "file", std::nullopt).value();
    // 4000 samples of unit 0 over eight blocks, in three batches: the odd ones
    // backwards, then the even ones, then every tenth again.
    const double t0 = 1767225600.0;
    SampleBatch odd, even, again;
    for (int i = 3999; i >= 0; --i) {
      (i % 2 == 1 ? odd : even).attitude.emplace_back(0, attitude_at(t0 + 2.0 * i));
      if (i % 10 == 0) again.attitude.emplace_back(0, attitude_at(t0 + 2.0 * i, 0.9));
    }
    ASSERT_TRUE(w->write(odd).ok());
    ASSERT_TRUE(w->write(even).ok());
    ASSERT_TRUE(w->write(again).ok());
    const auto summary = w->finish({});
    ASSERT_TRUE(summary.ok()) << summary.error();
    const StoreCount c = summary.value().samples.at("attitude/" + mission.units[0].name);
    EXPECT_EQ(c.stored, 4000U);
    EXPECT_EQ(c.duplicates, 400U);

    const auto in = s.samples().load_interval(t0 + 100.0, t0 + 7000.0);
    ASSERT_TRUE(in.ok()) << in.error();
    const auto& att = in.value().units.at(0).attitude;
    ASSERT_EQ(att.size(), 3450U);  // 100 <= 2i < 7000
    for (std::size_t i = 0; i < att.size(); ++i) {
      ASSERT_EQ(att[i].time, t0 + 100.0 + 2.0 * static_cast<double>(i));
      ASSERT_EQ(att[i].q.q0, 0.5);  // the first stored, not the batch that came again
    }
    // Pages of 333 after the last time seen give every sample once, in order.
    std::vector<double> paged;
    std::optional<double> after;
    while (true) {
      const auto page =
          s.samples().attitude_page(mission.units[0].name, std::nullopt, std::nullopt, after, 333);
      ASSERT_TRUE(page.ok()) << page.error();
      if (page.value().empty()) break;
      for (const auto& a : page.value()) paged.push_back(a.time);
      after = page.value().back().time;
    }
    ASSERT_EQ(paged.size(), 4000U);
    for (std::size_t i = 0; i < paged.size(); ++i)
      ASSERT_EQ(paged[i], t0 + 2.0 * static_cast<double>(i));
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace staracc::store
