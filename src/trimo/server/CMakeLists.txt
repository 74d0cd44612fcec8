trimo_add_library(NAME trimo_server
  SRCS offline_fusion.cc capture_server.cc calibration_session.cc server_report.cc
  DEPS trimo_calib trimo_pipeline trimo_sync trimo_formats trimo_net trimo_protocol trimo_util
       spdlog::spdlog nlohmann_json::nlohmann_json
  PRIVATE_DEPS fmt::fmt)
