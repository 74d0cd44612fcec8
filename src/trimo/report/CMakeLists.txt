trimo_add_library(NAME trimo_report SRCS session_report.cc view_consistency.cc
  DEPS trimo_calib trimo_formats trimo_kinematics trimo_sync trimo_protocol trimo_geometry trimo_util
  PRIVATE_DEPS fmt::fmt nlohmann_json::nlohmann_json)

trimo_add_test(NAME trimo_report_view_consistency_test SRCS view_consistency_test.cc
  DEPS trimo_report)
