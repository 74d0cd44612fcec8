protobuf_generate_cpp(TRIMO_PROTO_SRCS TRIMO_PROTO_HDRS trimo.proto)

# The generated code is not ours to keep warning-free; it gets its own
# library without -Werror.
add_library(trimo_protocol_messages STATIC ${TRIMO_PROTO_SRCS})
target_include_directories(trimo_protocol_messages PUBLIC
  ${PROJECT_BINARY_DIR}/src ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(trimo_protocol_messages PUBLIC protobuf::libprotobuf)
if(TRIMO_SANITIZE)
  target_compile_options(trimo_protocol_messages PRIVATE ${TRIMO_SANITIZER_FLAGS})
endif()
if(TRIMO_FUZZ)
  target_compile_options(trimo_protocol_messages PRIVATE
    -fsanitize=fuzzer-no-link,address,undefined)
endif()

trimo_add_library(NAME trimo_protocol
  SRCS framing.cc convert.cc
  DEPS trimo_protocol_messages trimo_calib trimo_geometry trimo_skeleton trimo_util)

trimo_add_test(NAME trimo_protocol_framing_test SRCS framing_test.cc
  DEPS trimo_protocol)
trimo_add_test(NAME trimo_protocol_convert_test SRCS convert_test.cc
  DEPS trimo_protocol)
trimo_add_fuzzer(NAME trimo_frame_decoder_fuzzer
  SRCS frame_decoder_fuzzer.cc DEPS trimo_protocol)
