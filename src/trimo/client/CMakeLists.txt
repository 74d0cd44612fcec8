trimo_add_library(NAME trimo_client
  SRCS sensor_client.cc sources.cc
  DEPS trimo_calib trimo_formats trimo_net trimo_sim trimo_protocol trimo_util
  PRIVATE_DEPS fmt::fmt spdlog::spdlog nlohmann_json::nlohmann_json)

trimo_add_test(NAME trimo_client_sources_test SRCS sources_test.cc DEPS trimo_client)
