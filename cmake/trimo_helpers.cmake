# Helpers that keep each folder's CMakeLists.txt to a few lines.
#
#   trimo_add_library(NAME foo SRCS a.cc b.cc DEPS trimo_util Eigen3::Eigen)
#   trimo_add_test(NAME foo_test SRCS foo_test.cc DEPS trimo_foo)
#   trimo_add_executable(NAME trimo SRCS main.cc DEPS ...)
#
# Warnings and sanitizers are set per target here, never in CMAKE_CXX_FLAGS.

# The sanitizers: AddressSanitizer and UndefinedBehaviorSanitizer without
# the checks that cost most of its compile time in the Boost and protobuf
# templates (viewer_server.cc: 98 s with all, 54 s without) and find what
# is otherwise found or harmless: `vptr` (trimo has almost no
# polymorphism), `alignment` (harmless on x86-64) and the null checks
# (ASan stops at any dereference of null).
set(TRIMO_SANITIZER_FLAGS -fsanitize=address,undefined
    -fno-sanitize=vptr,alignment,null,nonnull-attribute,returns-nonnull-attribute)

function(trimo_set_compile_options target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow
                                           -Wnon-virtual-dtor -Wold-style-cast)
  if(TRIMO_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
  if(TRIMO_SANITIZE)
    target_compile_options(${target} PRIVATE ${TRIMO_SANITIZER_FLAGS}
                                             -fno-omit-frame-pointer
                                             -fno-sanitize-recover=all)
    target_link_options(${target} PRIVATE ${TRIMO_SANITIZER_FLAGS})
    # GCC 12 reports std::string copies as overlapping memcpy when the
    # sanitizers are on (GCC bug 105651), a false positive.
    if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
      target_compile_options(${target} PRIVATE -Wno-restrict)
    endif()
  endif()
  if(TRIMO_FUZZ)
    # Coverage instrumentation for every library the fuzz targets link.
    target_compile_options(${target} PRIVATE
      -fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
    target_link_options(${target} PRIVATE -fsanitize=address,undefined)
  endif()
endfunction()

function(trimo_add_library)
  cmake_parse_arguments(ARG "" "NAME" "SRCS;DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(${ARG_NAME} STATIC ${ARG_SRCS})
  target_include_directories(${ARG_NAME} PUBLIC ${PROJECT_SOURCE_DIR}/src
                                                ${PROJECT_BINARY_DIR}/src)
  target_link_libraries(${ARG_NAME} PUBLIC ${ARG_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  trimo_set_compile_options(${ARG_NAME})
endfunction()

function(trimo_add_executable)
  cmake_parse_arguments(ARG "" "NAME;OUTPUT_NAME" "SRCS;DEPS" ${ARGN})
  add_executable(${ARG_NAME} ${ARG_SRCS})
  target_link_libraries(${ARG_NAME} PRIVATE ${ARG_DEPS})
  if(ARG_OUTPUT_NAME)
    set_target_properties(${ARG_NAME} PROPERTIES OUTPUT_NAME ${ARG_OUTPUT_NAME})
  endif()
  trimo_set_compile_options(${ARG_NAME})
endfunction()

# A unit test (GoogleTest). With TRIMO_BUILD_UNIT_TESTS off (the release
# build of scripts/test.sh, whose unit tests the sanitizer build runs) only
# those marked ALWAYS are built: the ones the sanitizer build leaves out.
function(trimo_add_test)
  cmake_parse_arguments(ARG "ALWAYS" "NAME" "SRCS;DEPS;LABELS" ${ARGN})
  if(NOT TRIMO_BUILD_TESTS)
    return()
  endif()
  if(NOT TRIMO_BUILD_UNIT_TESTS AND NOT ARG_ALWAYS)
    return()
  endif()
  add_executable(${ARG_NAME} ${ARG_SRCS})
  target_link_libraries(${ARG_NAME} PRIVATE ${ARG_DEPS} trimo_test_main
                                            GTest::gtest GTest::gmock)
  target_compile_definitions(${ARG_NAME} PRIVATE
    TRIMO_TEST_DATA_DIR="${TRIMO_DATA_DIR}")
  trimo_set_compile_options(${ARG_NAME})
  add_test(NAME ${ARG_NAME} COMMAND ${ARG_NAME})
  set_tests_properties(${ARG_NAME} PROPERTIES TIMEOUT 300
                       ENVIRONMENT "TRIMO_DATA_DIR=${TRIMO_DATA_DIR}")
  if(ARG_LABELS)
    set_tests_properties(${ARG_NAME} PROPERTIES LABELS "${ARG_LABELS}")
  endif()
endfunction()

# An end-to-end test: a shell script run with the `trimo` executable as its
# first argument, then ARGS.
#   trimo_add_script_test(NAME t SCRIPT t.sh [ARGS ...] [TIMEOUT s])
function(trimo_add_script_test)
  cmake_parse_arguments(ARG "" "NAME;SCRIPT;TIMEOUT" "ARGS" ${ARGN})
  if(NOT TRIMO_BUILD_TESTS)
    return()
  endif()
  add_test(NAME ${ARG_NAME}
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/${ARG_SCRIPT} $<TARGET_FILE:trimo> ${ARG_ARGS})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 120)
  endif()
  set(env "TRIMO_DATA_DIR=${TRIMO_DATA_DIR}")
  if(TRIMO_SANITIZE)
    # Tests that measure accuracy in real time relax it where the
    # sanitizers make every process several times slower.
    list(APPEND env "TRIMO_SANITIZED=1")
  endif()
  set_tests_properties(${ARG_NAME} PROPERTIES TIMEOUT ${ARG_TIMEOUT}
                       ENVIRONMENT "${env}")
endfunction()

function(trimo_add_fuzzer)
  cmake_parse_arguments(ARG "" "NAME" "SRCS;DEPS" ${ARGN})
  if(NOT TRIMO_FUZZ)
    # For clang-tidy's compile commands (scripts/tidy.sh): the target's
    # sources as objects nothing builds, libFuzzer's flags being clang's.
    if(TRIMO_TIDY)
      add_library(${ARG_NAME}_sources OBJECT EXCLUDE_FROM_ALL ${ARG_SRCS})
      target_link_libraries(${ARG_NAME}_sources PRIVATE ${ARG_DEPS})
      trimo_set_compile_options(${ARG_NAME}_sources)
    endif()
    return()
  endif()
  add_executable(${ARG_NAME} ${ARG_SRCS})
  target_link_libraries(${ARG_NAME} PRIVATE ${ARG_DEPS})
  trimo_set_compile_options(${ARG_NAME})
  target_compile_options(${ARG_NAME} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(${ARG_NAME} PRIVATE -fsanitize=fuzzer,address,undefined)
endfunction()
