trimo_add_library(NAME trimo_calib
  SRCS wand_detect.cc calibration.cc calibration_file.cc world_frame_error.cc
       floor_plane.cc
  DEPS trimo_geometry trimo_skeleton trimo_util Eigen3::Eigen
  PRIVATE_DEPS Ceres::ceres fmt::fmt nlohmann_json::nlohmann_json)

trimo_add_test(NAME trimo_calib_wand_detect_test SRCS wand_detect_test.cc DEPS trimo_calib trimo_sim)
trimo_add_test(NAME trimo_calib_calibration_test SRCS calibration_test.cc DEPS trimo_calib trimo_sim)
trimo_add_test(NAME trimo_calib_skeleton_calibration_test SRCS skeleton_calibration_test.cc DEPS trimo_calib trimo_sim)
trimo_add_test(NAME trimo_calib_floor_plane_test SRCS floor_plane_test.cc DEPS trimo_calib trimo_sim fmt::fmt)
