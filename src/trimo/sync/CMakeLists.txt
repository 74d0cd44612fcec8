trimo_add_library(NAME trimo_sync
  SRCS clock_sync.cc frame_aligner.cc motion_offset.cc
  DEPS trimo_skeleton trimo_util
  PRIVATE_DEPS fmt::fmt)

trimo_add_test(NAME trimo_sync_clock_sync_test SRCS clock_sync_test.cc DEPS trimo_sync trimo_sim)
trimo_add_test(NAME trimo_sync_frame_aligner_test SRCS frame_aligner_test.cc DEPS trimo_sync)
trimo_add_test(NAME trimo_sync_motion_offset_test SRCS motion_offset_test.cc DEPS trimo_sync trimo_sim)
