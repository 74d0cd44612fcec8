# Accuracy evaluations: the thesis's tables, reproduced on the simulator.
trimo_add_library(NAME trimo_eval
  SRCS table.cc clock_error_row.cc solver_eval.cc session_eval.cc sync_eval.cc sync_loopback_eval.cc
       calibration_eval.cc realism_eval.cc bias_eval.cc sweep_eval.cc alignment_eval.cc kinematics_eval.cc faults_eval.cc
       depth_calibration_eval.cc floor_marks_eval.cc import_eval.cc consistency_eval.cc
       simulated_session.cc keraal_measures.cc
  DEPS trimo_report trimo_client trimo_server trimo_pipeline trimo_kinematics trimo_calib trimo_fusion trimo_sync trimo_formats trimo_sim trimo_util nlohmann_json::nlohmann_json
  PRIVATE_DEPS fmt::fmt)
# Each evaluation keeps its helpers to itself under the same short names.
set_target_properties(trimo_eval PROPERTIES UNITY_BUILD OFF)

trimo_add_test(NAME trimo_eval_realism_test SRCS realism_eval_test.cc
  DEPS trimo_eval ALWAYS)
trimo_add_test(NAME trimo_eval_keraal_measures_test SRCS keraal_measures_test.cc
  DEPS trimo_eval)
