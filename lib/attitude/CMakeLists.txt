# SPDX-License-Identifier: Apache-2.0
staracc_module(attitude
  SOURCES src/quaternion.cpp src/rotation.cpp
  PUBLIC_DEPS staracc::core Eigen3::Eigen)
