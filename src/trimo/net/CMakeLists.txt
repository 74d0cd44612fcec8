trimo_add_library(NAME trimo_net
  SRCS connection.cc http_admission.cc token.cc
  DEPS trimo_protocol trimo_util Boost::boost Threads::Threads
  PRIVATE_DEPS fmt::fmt spdlog::spdlog)

trimo_add_test(NAME trimo_net_token_test SRCS token_test.cc DEPS trimo_net)
trimo_add_test(NAME trimo_net_http_admission_test SRCS http_admission_test.cc DEPS trimo_net)
trimo_add_fuzzer(NAME trimo_http_request_fuzzer SRCS http_request_fuzzer.cc
  DEPS trimo_net Boost::boost)
