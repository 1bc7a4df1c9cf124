# SPDX-License-Identifier: Apache-2.0
staracc_module(csv SOURCES src/reader.cpp src/writer.cpp PUBLIC_DEPS staracc::analysis)
