staracc_module(core SOURCES src/time.cpp src/text.cpp)
