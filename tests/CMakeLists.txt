staracc_test(core SOURCES core/time_test.cpp DEPS staracc::core)
staracc_test(attitude SOURCES attitude/quaternion_test.cpp attitude/rotation_test.cpp
             DEPS staracc::attitude)
staracc_test(analysis
  SOURCES analysis/series_test.cpp analysis/spline_test.cpp analysis/nea_test.cpp
          analysis/total_error_test.cpp analysis/boresight_angle_test.cpp
          analysis/stars_test.cpp analysis/interval_test.cpp
  DEPS staracc::analysis staracc::sim)
