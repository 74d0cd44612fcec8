trimo_add_executable(NAME trimo_framing_benchmark SRCS framing_benchmark.cc
  DEPS trimo_protocol benchmark::benchmark)
trimo_add_executable(NAME trimo_sim_benchmark SRCS sim_benchmark.cc
  DEPS trimo_calib trimo_formats trimo_sim benchmark::benchmark)
trimo_add_executable(NAME trimo_fusion_benchmark SRCS fusion_benchmark.cc
  DEPS trimo_fusion trimo_sim benchmark::benchmark)
trimo_add_executable(NAME trimo_kinematics_benchmark SRCS kinematics_benchmark.cc
  DEPS trimo_kinematics trimo_sim benchmark::benchmark)
