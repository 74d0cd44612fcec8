trimo_add_library(NAME trimo_kinematics
  SRCS body_model.cc inverse_kinematics.cc gait.cc live_kinematics.cc
  DEPS trimo_skeleton trimo_util Eigen3::Eigen
  PRIVATE_DEPS Ceres::ceres fmt::fmt)

trimo_add_test(NAME trimo_kinematics_body_model_test SRCS body_model_test.cc DEPS trimo_kinematics)
trimo_add_test(NAME trimo_kinematics_gait_test SRCS gait_test.cc DEPS trimo_kinematics)
