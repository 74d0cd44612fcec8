find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBLO REQUIRED IMPORTED_TARGET liblo)

trimo_add_library(NAME trimo_viz
  SRCS viewer_server.cc osc_stream.cc
  DEPS trimo_server trimo_protocol trimo_util
  PRIVATE_DEPS Boost::boost fmt::fmt spdlog::spdlog nlohmann_json::nlohmann_json
               PkgConfig::LIBLO)
