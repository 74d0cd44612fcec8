trimo_add_library(NAME trimo_server
  SRCS offline_fusion.cc offline_calibration.cc capture_server.cc calibration_session.cc server_report.cc
       depth_wand_finder.cc
  DEPS trimo_calib trimo_pipeline trimo_sync trimo_formats trimo_net trimo_protocol trimo_util
       spdlog::spdlog nlohmann_json::nlohmann_json
  PRIVATE_DEPS fmt::fmt)

trimo_add_test(NAME trimo_server_depth_wand_finder_test SRCS depth_wand_finder_test.cc
  DEPS trimo_server trimo_sim)
trimo_add_test(NAME trimo_server_report_test SRCS server_report_test.cc
  DEPS trimo_server)
