trimo_add_library(NAME trimo_report SRCS session_report.cc
  DEPS trimo_formats trimo_kinematics trimo_sync trimo_protocol trimo_geometry trimo_util
  PRIVATE_DEPS fmt::fmt nlohmann_json::nlohmann_json)
