#pragma once
/// @file
/// The subset of ONNX's protobuf messages (onnx/onnx.proto) that a ResNet-family backbone uses,
/// decoded with protobuf_wire.h. Unknown fields are skipped, as protobuf does. Byte payloads
/// (raw_data, strings) are views into the caller's buffer, which must outlive the model.
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace rapl::graph::onnx {

/// TensorProto.DataType values used here.
enum DataType : std::int32_t { kFloat = 1, kUint8 = 2, kInt8 = 3, kInt32 = 6, kInt64 = 7, kFloat16 = 10, kDouble = 11 };
const char* data_type_name(std::int32_t type);

struct TensorProto {
  std::string name;
  std::vector<std::int64_t> dims;
  std::int32_t data_type = 0;
  std::string_view raw_data;
  bool has_raw_data = false;
  std::vector<float> float_data;
  std::vector<std::int64_t> int64_data;  ///< int64_data, and int32_data widened
  std::vector<double> double_data;
  bool external = false;                 ///< data_location == EXTERNAL
  bool segmented = false;
};

/// AttributeProto.AttributeType values.
enum AttributeType : std::int32_t { kAttrFloat = 1, kAttrInt = 2, kAttrString = 3, kAttrTensor = 4, kAttrGraph = 5,
                                     kAttrFloats = 6, kAttrInts = 7, kAttrStrings = 8 };

struct AttributeProto {
  std::string name;
  std::int32_t type = 0;
  float f = 0;
  std::int64_t i = 0;
  std::string s;
  std::vector<TensorProto> t;  ///< zero or one
  std::vector<float> floats;
  std::vector<std::int64_t> ints;
  bool has_f = false, has_i = false, has_s = false, has_graph = false;
  std::string ref_attr_name;
};

struct NodeProto {
  std::string name, op_type, domain;
  std::vector<std::string> inputs, outputs;
  std::vector<AttributeProto> attributes;
};

struct Dimension {
  bool has_value = false;
  std::int64_t value = 0;
  std::string param;
};

struct ValueInfoProto {
  std::string name;
  std::int32_t elem_type = 0;
  bool has_tensor_type = false, has_shape = false;
  std::vector<Dimension> dims;
};

struct GraphProto {
  std::string name;
  std::vector<NodeProto> nodes;
  std::vector<TensorProto> initializers;
  std::size_t sparse_initializers = 0;
  std::vector<ValueInfoProto> inputs, outputs;
};

struct OpsetId {
  std::string domain;
  std::int64_t version = 0;
};

struct ModelProto {
  std::int64_t ir_version = 0;
  std::string producer_name, producer_version;
  std::vector<OpsetId> opsets;
  bool has_graph = false;
  GraphProto graph;
  std::size_t functions = 0;
};

/// Decodes a ModelProto. @throws pb::ParseError (with a byte offset and the message path).
ModelProto parse_model(std::string_view bytes);

}  // namespace rapl::graph::onnx
