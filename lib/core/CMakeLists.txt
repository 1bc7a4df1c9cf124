staracc_module(core SOURCES src/time.cpp src/time_scales.cpp src/text.cpp)
