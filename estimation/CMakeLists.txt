# hilt::estimation: segmentation, azimuth-stair and velocity-stair estimators, rate-linearity fit,
# precision planning.
hilt_library(estimation SOURCES
  series.cpp
  huge_pages.cpp
  stream_breaks.cpp
  gravity.cpp
  least_squares.cpp
  segmentation.cpp
  rate_linearity.cpp
  gyro_encoder.cpp
  gyro_accel.cpp
  analysis.cpp
  result_format.cpp
  scheme_geometry.cpp
  precision_plan.cpp
)
target_link_libraries(hilt_estimation
  PUBLIC hilt::core hilt::rins_io Eigen3::Eigen nlohmann_json::nlohmann_json
  PRIVATE Boost::headers fmt::fmt Threads::Threads)
