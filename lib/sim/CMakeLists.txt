staracc_module(sim SOURCES src/scenario.cpp src/simulate.cpp PUBLIC_DEPS staracc::analysis)
