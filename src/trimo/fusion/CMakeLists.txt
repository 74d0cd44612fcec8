trimo_add_library(NAME trimo_fusion
  SRCS trilateration.cc occlusion.cc fuser.cc body_fusion.cc people_tracker.cc
  DEPS trimo_geometry trimo_skeleton trimo_util Eigen3::Eigen
  PRIVATE_DEPS fmt::fmt)

trimo_add_test(NAME trimo_fusion_trilateration_test SRCS trilateration_test.cc DEPS trimo_fusion)
trimo_add_test(NAME trimo_fusion_occlusion_test SRCS occlusion_test.cc DEPS trimo_fusion)
trimo_add_test(NAME trimo_fusion_fuser_test SRCS fuser_test.cc DEPS trimo_fusion)
trimo_add_test(NAME trimo_fusion_body_fusion_test SRCS body_fusion_test.cc DEPS trimo_fusion trimo_sim)
trimo_add_test(NAME trimo_fusion_people_tracker_test SRCS people_tracker_test.cc DEPS trimo_fusion trimo_sim)
