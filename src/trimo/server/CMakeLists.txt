trimo_add_library(NAME trimo_server
  SRCS offline_fusion.cc capture_server.cc live_fusion.cc
  DEPS trimo_calib trimo_fusion trimo_sync trimo_io trimo_net trimo_protocol trimo_util spdlog::spdlog
  PRIVATE_DEPS fmt::fmt)

trimo_add_test(NAME trimo_server_live_fusion_test SRCS live_fusion_test.cc DEPS trimo_server trimo_sim)
