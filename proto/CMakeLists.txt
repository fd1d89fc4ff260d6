# The wire schema: birdseye.proto and the Foxglove well-known schemas birdseye writes to logs.
# Only core/wire includes the generated headers.
set(PROTOS
  ${CMAKE_CURRENT_SOURCE_DIR}/birdseye.proto
  ${CMAKE_CURRENT_SOURCE_DIR}/foxglove/geometry.proto
  ${CMAKE_CURRENT_SOURCE_DIR}/foxglove/PoseInFrame.proto
  ${CMAKE_CURRENT_SOURCE_DIR}/foxglove/FrameTransform.proto
  ${CMAKE_CURRENT_SOURCE_DIR}/foxglove/SceneUpdate.proto)
file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/gen/proto)
add_library(birdseye_proto STATIC ${PROTOS})
protobuf_generate(TARGET birdseye_proto LANGUAGE cpp
  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
  PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR}/gen/proto)
target_include_directories(birdseye_proto PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/gen ${CMAKE_CURRENT_BINARY_DIR}/gen/proto)
target_link_libraries(birdseye_proto PUBLIC protobuf::libprotobuf)
