# Host tuner: plain C++ (no SystemC): histogram metrics, criteria, policies.
# The SystemC host_tuner module (TLM initiator) links this library.
add_library(sehdr_tuner STATIC
  tuner_config.cpp
  histogram_math.cpp
  code_histogram.cpp  # the counts of cv::calcHist, without libopencv_imgproc
  hist_correlation.cpp  # cv::compareHist HISTCMP_CORREL, bit for bit
  cdf_criteria.cpp
  literal_criteria.cpp
  criterion.cpp
  metrics_engine.cpp
  fixed_policy.cpp
  paper_policy.cpp
  search_policy.cpp
  from_previous_policy.cpp
  dynamic_step_policy.cpp
  golden_policy.cpp
  policy.cpp
)
target_include_directories(sehdr_tuner PUBLIC ${CMAKE_SOURCE_DIR}/models)
target_link_libraries(sehdr_tuner PUBLIC opencv_core sehdr_config
                      nlohmann_json::nlohmann_json)
