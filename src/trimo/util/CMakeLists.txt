trimo_add_library(NAME trimo_util
  SRCS status.cc data_dir.cc logging.cc version.cc progress.cc console.cc histogram.cc
  DEPS spdlog::spdlog fmt::fmt)
target_compile_definitions(trimo_util PRIVATE
  TRIMO_DATA_DIR_DEFAULT="${TRIMO_DATA_DIR}"
  TRIMO_WEB_DIR_DEFAULT="${PROJECT_SOURCE_DIR}/web"
  TRIMO_VERSION="${PROJECT_VERSION}")

if(TRIMO_BUILD_TESTS)
  add_library(trimo_test_main STATIC test_main.cc)
  target_link_libraries(trimo_test_main PUBLIC GTest::gtest GTest::gmock)
endif()

trimo_add_test(NAME trimo_util_status_test SRCS status_test.cc DEPS trimo_util)
trimo_add_test(NAME trimo_util_console_test SRCS console_test.cc DEPS trimo_util)
trimo_add_test(NAME trimo_util_histogram_test SRCS histogram_test.cc DEPS trimo_util)
trimo_add_test(NAME trimo_util_option_check_test SRCS option_check_test.cc DEPS trimo_util)
