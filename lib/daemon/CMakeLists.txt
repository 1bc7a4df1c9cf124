# SPDX-License-Identifier: Apache-2.0
# The daemon's runtime: config and settings, the log, systemd's notifications and
# heartbeats, the links (Asio sockets and the drop directory) with their raw archives,
# the store writer, the alert threads, the start checks and the daemon's metrics.
# `service/` keeps main() and the thin command files over it.
find_package(Boost 1.74 REQUIRED)  # Asio for the links
find_package(Threads REQUIRED)
# sd_notify for systemd's Type=notify and watchdog (systemd.hpp).
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBSYSTEMD REQUIRED IMPORTED_TARGET GLOBAL libsystemd)
staracc_module(daemon
  SOURCES src/config.cpp src/settings.cpp src/log.cpp src/systemd.cpp src/raw_archive.cpp
          src/store_writer.cpp src/links.cpp src/alert_threads.cpp src/metrics.cpp
          src/start_checks.cpp src/daemon.cpp
  PUBLIC_DEPS staracc::api staracc::jobs staracc::alerts staracc::store staracc::link
              staracc::report
  PRIVATE_DEPS Boost::headers Threads::Threads PkgConfig::LIBSYSTEMD)
