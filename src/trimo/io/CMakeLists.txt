trimo_add_library(NAME trimo_io
  SRCS text_file.cc recording.cc kinect_mapping.cc bvh.cc asf_amc.cc
       ntu_skeleton.cc trc.cc file_info.cc scenario.cc simulation_writer.cc
       export.cc c3d.cc ground_truth.cc
  DEPS trimo_protocol trimo_sim trimo_kinematics trimo_skeleton trimo_util Eigen3::Eigen
  PRIVATE_DEPS Boost::boost fmt::fmt nlohmann_json::nlohmann_json)

trimo_add_test(NAME trimo_io_recording_test SRCS recording_test.cc DEPS trimo_io)
trimo_add_test(NAME trimo_io_bvh_test SRCS bvh_test.cc DEPS trimo_io)
trimo_add_test(NAME trimo_io_asf_amc_test SRCS asf_amc_test.cc DEPS trimo_io)
trimo_add_test(NAME trimo_io_ntu_skeleton_test SRCS ntu_skeleton_test.cc DEPS trimo_io)
trimo_add_test(NAME trimo_io_trc_test SRCS trc_test.cc DEPS trimo_io)
trimo_add_test(NAME trimo_io_file_info_test SRCS file_info_test.cc DEPS trimo_io)
trimo_add_test(NAME trimo_io_scenario_test SRCS scenario_test.cc DEPS trimo_io)
trimo_add_test(NAME trimo_io_export_test SRCS export_test.cc DEPS trimo_io)
trimo_add_test(NAME trimo_io_c3d_test SRCS c3d_test.cc DEPS trimo_io)
trimo_add_fuzzer(NAME trimo_reader_fuzzer SRCS reader_fuzzer.cc
  DEPS trimo_io trimo_calib)
