set(TRIMO_COMMAND_SRCS info_command.cc simulate_command.cc fuse_command.cc network_commands.cc
  export_command.cc calibrate_command.cc demo_command.cc report_command.cc
  import_command.cc)
set(TRIMO_COMMAND_DEPS CLI11::CLI11 trimo_client trimo_server trimo_viz trimo_formats trimo_sim trimo_report trimo_util
  nlohmann_json::nlohmann_json fmt::fmt)
if(TRIMO_BUILD_EVALS)
  list(APPEND TRIMO_COMMAND_SRCS eval_command.cc)
  list(APPEND TRIMO_COMMAND_DEPS trimo_eval)
endif()
trimo_add_library(NAME trimo_commands SRCS ${TRIMO_COMMAND_SRCS} DEPS ${TRIMO_COMMAND_DEPS})
if(TRIMO_BUILD_EVALS)
  target_compile_definitions(trimo_commands PUBLIC TRIMO_WITH_EVALS=1)
endif()

trimo_add_executable(NAME trimo SRCS main.cc DEPS trimo_commands)
set_target_properties(trimo PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

trimo_add_script_test(NAME trimo_help_smoke_test SCRIPT help_smoke_test.sh TIMEOUT 60)
trimo_add_script_test(NAME trimo_simulate_smoke_test SCRIPT simulate_smoke_test.sh
  ARGS ${TRIMO_DATA_DIR})
if(TRIMO_BUILD_EVALS)
  trimo_add_script_test(NAME trimo_eval_smoke_test SCRIPT eval_smoke_test.sh TIMEOUT 600)
  trimo_add_script_test(NAME trimo_eval_faults_test SCRIPT eval_faults_test.sh TIMEOUT 300)
  if(TRIMO_BUILD_TESTS)
    # The two longest (mostly waiting on processes): started first, so
    # that the others run beside them.
    set_tests_properties(trimo_eval_smoke_test trimo_eval_faults_test
                         PROPERTIES COST 1000)
  endif()
endif()
trimo_add_script_test(NAME trimo_fuse_smoke_test SCRIPT fuse_smoke_test.sh
  ARGS ${TRIMO_DATA_DIR})
trimo_add_script_test(NAME trimo_import_test SCRIPT import_test.sh
  ARGS ${TRIMO_DATA_DIR})
trimo_add_script_test(NAME trimo_c3d_test SCRIPT c3d_test.sh ARGS ${PROJECT_SOURCE_DIR})
trimo_add_script_test(NAME trimo_mot_test SCRIPT mot_test.sh ARGS ${PROJECT_SOURCE_DIR})
trimo_add_script_test(NAME trimo_network_4_clients_test SCRIPT network_smoke_test.sh ARGS 4)
trimo_add_script_test(NAME trimo_network_16_clients_test SCRIPT network_smoke_test.sh ARGS 16)
trimo_add_script_test(NAME trimo_python_client_test SCRIPT python_client_test.sh
  ARGS ${PROJECT_SOURCE_DIR})
trimo_add_script_test(NAME trimo_untimely_frame_test SCRIPT untimely_frame_test.sh)
trimo_add_script_test(NAME trimo_hostile_peers_test SCRIPT hostile_peers_test.sh
  ARGS ${PROJECT_SOURCE_DIR} TIMEOUT 180)
trimo_add_script_test(NAME trimo_sensor_limits_test SCRIPT sensor_limits_test.sh
  ARGS ${PROJECT_SOURCE_DIR} TIMEOUT 120)
trimo_add_script_test(NAME trimo_viewer_security_test SCRIPT viewer_security_test.sh)
trimo_add_script_test(NAME trimo_reconnect_test SCRIPT reconnect_test.sh
  ARGS ${PROJECT_SOURCE_DIR} TIMEOUT 120)
trimo_add_script_test(NAME trimo_demo_test SCRIPT demo_test.sh TIMEOUT 300)
trimo_add_script_test(NAME trimo_calibrate_live_test SCRIPT calibrate_live_test.sh TIMEOUT 180)
trimo_add_script_test(NAME trimo_calibrate_no_marks_test SCRIPT calibrate_no_marks_test.sh TIMEOUT 240)
if(TRIMO_BUILD_TESTS)
  # Four clients rendering depth frames: beside the demo test under the
  # sanitizers they find the wand at a fifth of their rate, too few
  # positions to calibrate from in 20 s.
  set_tests_properties(trimo_calibrate_live_test trimo_calibrate_no_marks_test
    PROPERTIES RUN_SERIAL TRUE)
endif()
# Depth at 10 Hz: at 5 Hz the floor marks' rests are a few frames each,
# and with the machine busy one run in several came out near the 5 mm
# bound (5.5 mm; 1.9-2.4 mm when not busy); at 10 Hz twice the wand
# positions, 1.4-1.9 mm with a core kept busy beside it.
# Under the sanitizers only the pipe bridge: it is the one that runs trimo's
# own client (the Python client's side there is the server alone, which the
# pipe's run exercises as well), and the test runs alone, so half its time
# is time off the whole suite.
if(TRIMO_SANITIZE)
  set(TRIMO_BRIDGES pipe)
else()
  set(TRIMO_BRIDGES both)
endif()
trimo_add_script_test(NAME trimo_bridge_calibration_test SCRIPT bridge_calibration_test.sh
  ARGS ${PROJECT_SOURCE_DIR} thesis4 ${TRIMO_BRIDGES} 10 TIMEOUT 300)
if(TRIMO_BUILD_TESTS)
  # Four bridges replaying depth in real time while the server finds the
  # wand in it: the sanitizer suite's other tests would starve it.
  set_tests_properties(trimo_bridge_calibration_test PROPERTIES RUN_SERIAL TRUE)
endif()
trimo_add_script_test(NAME trimo_viewer_browser_test SCRIPT viewer_browser_test.sh
  ARGS ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/test-artifacts TIMEOUT 120)
trimo_add_script_test(NAME trimo_osc_test SCRIPT osc_test.sh TIMEOUT 60)
trimo_add_script_test(NAME trimo_report_browser_test SCRIPT report_browser_test.sh
  ARGS ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/test-artifacts TIMEOUT 120)
