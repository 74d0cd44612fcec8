# File formats: trimo's recording, the motion files it reads (BVH, ASF/AMC,
# C3D, NTU RGB+D, TRC) with the mapping of their skeletons to the Kinect's
# joints, and the exports (each writer beside its reader).
trimo_add_library(NAME trimo_formats
  SRCS text_file.cc recording.cc kinect_mapping.cc bvh.cc asf_amc.cc
       ntu_skeleton.cc trc.cc file_info.cc export.cc c3d.cc ground_truth.cc
       recording_clocks.cc k4abt_json.cc body_csv.cc session_import.cc
       sensor_export.cc keraal.cc
  DEPS trimo_protocol trimo_sync trimo_kinematics trimo_skeleton trimo_util Eigen3::Eigen
  PRIVATE_DEPS Boost::boost fmt::fmt nlohmann_json::nlohmann_json)

trimo_add_test(NAME trimo_formats_recording_test SRCS recording_test.cc DEPS trimo_formats)
trimo_add_test(NAME trimo_formats_bvh_test SRCS bvh_test.cc DEPS trimo_formats)
trimo_add_test(NAME trimo_formats_asf_amc_test SRCS asf_amc_test.cc DEPS trimo_formats)
trimo_add_test(NAME trimo_formats_ntu_skeleton_test SRCS ntu_skeleton_test.cc DEPS trimo_formats trimo_sim)
trimo_add_test(NAME trimo_formats_trc_test SRCS trc_test.cc DEPS trimo_formats)
trimo_add_test(NAME trimo_formats_file_info_test SRCS file_info_test.cc DEPS trimo_formats)
trimo_add_test(NAME trimo_formats_export_test SRCS export_test.cc DEPS trimo_formats trimo_sim)
trimo_add_test(NAME trimo_formats_c3d_test SRCS c3d_test.cc DEPS trimo_formats trimo_sim)
# Every reader, the scenario's included (it names motion files).
trimo_add_fuzzer(NAME trimo_reader_fuzzer SRCS reader_fuzzer.cc
  DEPS trimo_formats trimo_sim trimo_calib)
trimo_add_test(NAME trimo_formats_k4abt_json_test SRCS k4abt_json_test.cc DEPS trimo_formats nlohmann_json::nlohmann_json)
trimo_add_test(NAME trimo_formats_keraal_test SRCS keraal_test.cc DEPS trimo_formats fmt::fmt)
trimo_add_test(NAME trimo_formats_body_csv_test SRCS body_csv_test.cc DEPS trimo_formats)
trimo_add_test(NAME trimo_formats_session_import_test SRCS session_import_test.cc DEPS trimo_formats trimo_sim)
