trimo_add_library(NAME trimo_pipeline SRCS fusion_pipeline.cc
  DEPS trimo_fusion trimo_kinematics trimo_protocol trimo_skeleton trimo_util
  PRIVATE_DEPS fmt::fmt)

trimo_add_test(NAME trimo_pipeline_fusion_pipeline_test SRCS fusion_pipeline_test.cc
  DEPS trimo_pipeline trimo_sim)
