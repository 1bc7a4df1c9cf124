# SPDX-License-Identifier: Apache-2.0
staracc_module(core SOURCES src/allocator.cpp src/data_dir.cpp src/result.cpp src/time.cpp src/time_scales.cpp src/text.cpp)
