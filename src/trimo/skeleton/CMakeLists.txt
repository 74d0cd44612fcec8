trimo_add_library(NAME trimo_skeleton
  SRCS joints.cc body_frame.cc motion_clip.cc tracker_statistics.cc tracker_bias.cc facing.cc k4abt_joints.cc
  DEPS trimo_geometry trimo_util Eigen3::Eigen)

trimo_add_test(NAME trimo_skeleton_joints_test SRCS joints_test.cc
  DEPS trimo_skeleton)

trimo_add_test(NAME trimo_skeleton_tracker_statistics_test
  SRCS tracker_statistics_test.cc DEPS trimo_skeleton)

trimo_add_test(NAME trimo_skeleton_tracker_bias_test
  SRCS tracker_bias_test.cc DEPS trimo_skeleton)

trimo_add_test(NAME trimo_skeleton_facing_test SRCS facing_test.cc
  DEPS trimo_skeleton)
