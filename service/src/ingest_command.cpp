// SPDX-License-Identifier: Apache-2.0
// staracc ingest: archive files of CADUs into the store.

#include <unistd.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "options.hpp"
#include "staracc/link/counters_json.hpp"
#include "staracc/link/decoder.hpp"
#include "staracc/store/store.hpp"

namespace staracc::service {
namespace {

// Progress on stderr: on a terminal a line redrawn twice a second; into a log or a
// pipe a line of its own every 10 s, so that a long ingest shows it is alive without
// filling the log (a short one prints nothing). Each gives the share done, the rate
// and the time left at that rate.
class Progress {
 public:
  Progress(std::string name, std::uintmax_t total)
      : name_(std::move(name)),
        total_(total),
        tty_(isatty(STDERR_FILENO) == 1),
        start_(std::chrono::steady_clock::now()),
        last_(start_) {}

  void update(std::uintmax_t done) {
    const auto now = std::chrono::steady_clock::now();
    const auto every = tty_ ? std::chrono::milliseconds(500) : std::chrono::milliseconds(10000);
    if (now - last_ < every && !(tty_ && done >= total_)) return;
    last_ = now;
    const double secs = std::chrono::duration<double>(now - start_).count();
    const double mb = static_cast<double>(done) / 1e6;
    const double rate = secs > 0 ? mb / secs : 0.0;
    const double pct =
        total_ > 0 ? 100.0 * static_cast<double>(done) / static_cast<double>(total_) : 100.0;
    const double left_s =
        rate > 0 && total_ > done ? static_cast<double>(total_ - done) / 1e6 / rate : 0.0;
    std::fprintf(stderr, "%sstaracc ingest: %s: %5.1f %%  %.1f MB  %.1f MB/s  %.0f s left%s",
                 tty_ ? "\r" : "", name_.c_str(), pct, mb, rate, left_s, tty_ ? " " : "\n");
    shown_ = tty_;
  }
  ~Progress() {
    if (shown_) std::fputc('\n', stderr);
  }

 private:
  std::string name_;
  std::uintmax_t total_;
  bool tty_;
  bool shown_ = false;
  std::chrono::steady_clock::time_point start_, last_;
};

nlohmann::json stored_json(const std::map<std::string, store::StoreCount>& samples) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [key, c] : samples)
    j[key] = {{"stored", c.stored}, {"duplicates", c.duplicates}};
  return j;
}

struct IngestFlags {
  std::string db_path, mission_path;
  std::vector<std::string> files;
  bool randomized = false;
  std::string input;  // empty: the dictionary's link.input
};

// The flags; an exit code when the command is done (--help, a usage error).
std::optional<int> parse_ingest_flags(std::span<char* const> args, IngestFlags& f) {
  OptionParser p(
      "staracc ingest --db PATH [--mission FILE|NAME] [--input cadu|packets] [--randomized] "
      "FILE...",
      "Decodes ground-station archive files (plain streams of CADUs, ICD section 1, or\n"
      "level-0 files of space packets back to back, as the mission dictionary's\n"
      "link.input or --input says) and stores their star tracker samples. Ingesting a\n"
      "file again, or archives that\n"
      "overlap, stores each sample once; an ingest that was killed is completed by\n"
      "running it again. Ends with a JSON summary on stdout: the link counters, the\n"
      "samples stored per kind and unit, and the duplicates.");
  p.value("db", "PATH|URI",
          "the store: an SQLite file (created if missing) or a postgresql:// URI of a database",
          &f.db_path);
  p.mission(&f.mission_path);
  p.value("input", "KIND",
          "cadu (CADUs of TM frames) or packets (level-0: packets back to back); "
          "overrides the dictionary",
          &f.input);
  p.flag("randomized", "the frames are CCSDS-randomised (overrides the dictionary)", &f.randomized);
  p.positionals("FILE...", "archive files to ingest", &f.files);
  if (const auto done = p.parse_command_line(args, "staracc ingest")) return done;
  if (f.db_path.empty() || f.files.empty()) {
    std::fprintf(stderr, "staracc ingest: give --db PATH and at least one FILE (see --help)\n");
    return kExitUsage;
  }
  if (!f.input.empty() && !mission::parse_input(f.input)) {
    std::fprintf(stderr, "staracc ingest: --input is cadu or packets, not '%s'\n", f.input.c_str());
    return kExitUsage;
  }
  return std::nullopt;
}

// What ingesting one file came to: its summary, or why not; `store_failed` when the
// store itself could not start it, so no later file would fare better.
struct FileIngest {
  Result<nlohmann::json> summary;
  telemetry::LinkCounters counters;
  bool store_failed = false;
};

// A file of CADUs read as level-0 packets would decode its sync markers and frame
// headers as packet headers into samples of any date: refused, naming the mode that
// fits. The stream is left at its start.
std::optional<std::string> wrong_input_mode(std::istream& in, const mission::MissionDictionary& m) {
  if (m.input != mission::Input::kPackets) return std::nullopt;
  std::array<unsigned char, 4> head{};
  in.read(reinterpret_cast<char*>(head.data()), head.size());
  const bool sync =
      in.gcount() == 4 && head == std::array<unsigned char, 4>{0x1A, 0xCF, 0xFC, 0x1D};
  in.clear();
  in.seekg(0);
  if (!sync) return std::nullopt;
  return "starts with the CCSDS sync marker 1ACFFC1D: it is a stream of CADUs, not level-0 "
         "packets; give --input cadu";
}

FileIngest ingest_file(store::Store& store, const mission::MissionDictionary& m,
                       const std::string& file, std::vector<char>& chunk) {
  std::error_code ec;
  const auto size = std::filesystem::file_size(file, ec);
  std::ifstream in(file, std::ios::binary);
  if (ec || !in)
    return {make_error(file + ": cannot read: " + (ec ? ec.message() : "cannot open")), {}};
  if (auto wrong = wrong_input_mode(in, m)) return {make_error(file + ": " + *wrong), {}};
  auto writer = store.samples().begin_ingest(m, std::filesystem::absolute(file).string(), "file",
                                             static_cast<std::int64_t>(size));
  if (!writer) return {writer.failure(), {}, true};
  link::Decoder decoder(m, *writer.value());
  Progress progress(file, size);
  std::uintmax_t done = 0;
  while (in) {
    in.read(chunk.data(), static_cast<std::streamsize>(chunk.size()));
    const auto n = static_cast<std::size_t>(in.gcount());
    if (n == 0) break;
    decoder.push({reinterpret_cast<const std::uint8_t*>(chunk.data()), n});
    done += n;
    progress.update(done);
    if (writer.value()->error()) break;
  }
  decoder.finish();
  const telemetry::LinkCounters& c = decoder.counters();
  // A file that yields nothing was not this mission's downlink, or the dictionary
  // does not fit it: exit 1 saying which, never 0 with nothing stored.
  if (const auto no_samples = link::why_no_samples(c, m)) {
    writer.value()->fail(*no_samples);
    return {make_error(file + ": " + *no_samples), {}};
  }
  auto result = writer.value()->finish(c);
  if (!result) return {result.failure(), {}};
  // Stored, but not all of it: the samples refused as implausible are said, not only
  // counted (the exit stays 0: what was plausible is in the store).
  if (const auto refused = link::implausible_samples(c, m)) {
    std::fprintf(stderr, "staracc ingest: %s: warning: samples not stored: %s\n", file.c_str(),
                 refused->c_str());
  }
  std::uint64_t duplicates = 0, stored = 0;
  for (const auto& [key, n] : result.value().samples) {
    duplicates += n.duplicates;
    stored += n.stored;
  }
  return {nlohmann::json{{"file", file},
                         {"bytes", c.bytes},
                         {"counters", link::counters_json(c)},
                         {"samples", stored_json(result.value().samples)},
                         {"stored", stored},
                         {"duplicates", duplicates}},
          c};
}

}  // namespace

int ingest_command(std::span<char* const> args) {
  IngestFlags f;
  if (const auto done = parse_ingest_flags(args, f)) return *done;
  auto mission = mission::load_mission_or_default(f.mission_path);
  if (!mission) {
    std::fprintf(stderr, "staracc ingest: %s\n", mission.error().c_str());
    return kExitFailure;
  }
  mission::MissionDictionary m = std::move(mission).value();
  if (f.randomized) m.frames.randomized = true;
  if (!f.input.empty()) m.input = *mission::parse_input(f.input);
  if (m.input == mission::Input::kCadu && !m.frames.spacecraft_id) {
    std::fprintf(stderr,
                 "staracc ingest: the mission dictionary names no link.spacecraft_id, so its "
                 "CADUs cannot be read (a level-0 file is --input packets)\n");
    return kExitFailure;
  }
  auto store = store::Store::open(f.db_path, m);
  if (store) {
    // A damaged store is refused before anything is written into it.
    if (auto sound = store.value().check(); !sound) store = sound.failure().in(f.db_path + ": ");
  }
  if (!store) {
    std::fprintf(stderr, "staracc ingest: %s\n", store.error().c_str());
    return kExitFailure;
  }
  nlohmann::json summary = {{"database", store::redacted_location(f.db_path)},
                            {"mission", m.mission},
                            {"sources", nlohmann::json::array()}};
  telemetry::LinkCounters total;
  int status = kExitOk;
  std::vector<char> chunk(1 << 20);
  for (const std::string& file : f.files) {
    FileIngest one = ingest_file(store.value(), m, file, chunk);
    if (!one.summary) {
      std::fprintf(stderr, "staracc ingest: %s\n", one.summary.error().c_str());
      if (one.store_failed) return kExitFailure;
      status = kExitFailure;
      continue;
    }
    summary["sources"].push_back(std::move(one.summary).value());
    total += one.counters;
  }
  summary["counters"] = link::counters_json(total);
  std::cout << summary.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) << '\n';
  return status;
}

}  // namespace staracc::service
