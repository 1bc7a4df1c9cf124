# SPDX-License-Identifier: Apache-2.0
staracc_module(analysis
  SOURCES src/figures.cpp src/catalogue.cpp src/series.cpp src/spline.cpp src/nea.cpp src/total_error.cpp
          src/boresight_angle.cpp src/stars.cpp src/health.cpp src/interval.cpp
          src/spectrum.cpp src/relative.cpp src/coverage.cpp src/uncertainty.cpp
  PUBLIC_DEPS staracc::attitude staracc::telemetry)
