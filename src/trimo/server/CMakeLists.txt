trimo_add_library(
    NAME trimo_server SRCS offline_fusion.cc capture_server.cc calibration_session.cc DEPS trimo_calib
        trimo_pipeline trimo_sync trimo_io trimo_net trimo_protocol trimo_util
            spdlog::spdlog PRIVATE_DEPS fmt::fmt)
