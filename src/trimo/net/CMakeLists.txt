trimo_add_library(NAME trimo_net
  SRCS connection.cc token.cc
  DEPS trimo_protocol trimo_util Boost::boost Threads::Threads
  PRIVATE_DEPS fmt::fmt spdlog::spdlog)

trimo_add_test(NAME trimo_net_token_test SRCS token_test.cc DEPS trimo_net)
