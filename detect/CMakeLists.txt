# gapf::detect: YOLOv8 ONNX detection on OpenCV DNN (see README.md).
# The ONNX protobuf (Debian's libonnx-dev) parses and cuts the model before OpenCV sees it.
find_package(Protobuf REQUIRED)
find_package(ONNX REQUIRED)

gapf_add_module(detect)
target_include_directories(gapf_detect SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(gapf_detect
  PUBLIC gapf::world ${OpenCV_LIBS}
  PRIVATE onnx_proto protobuf::libprotobuf nlohmann_json::nlohmann_json)
