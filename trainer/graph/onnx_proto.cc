#include "trainer/graph/onnx_proto.h"

#include "trainer/graph/protobuf_wire.h"

namespace rapl::graph::onnx {
namespace {

using pb::Field;
using pb::Reader;

std::string str(const Field& f, const char* what) { return std::string(pb::as_bytes(f, what)); }

std::int32_t int32(const Field& f, const char* what) {
  const std::int64_t v = pb::as_int64(f, what);
  if (v < INT32_MIN || v > INT32_MAX) throw pb::ParseError(std::string(what) + " out of int32 range at byte " + std::to_string(f.offset));
  return static_cast<std::int32_t>(v);
}

// Runs `body` for each field of the message; adds `path` to errors raised inside.
template <typename Body>
void for_fields(const Field& msg, const std::string& path, Body body) {
  try {
    Reader r(pb::as_bytes(msg, path.c_str()), msg.offset);
    Field f;
    while (r.next(&f)) body(f);
  } catch (const pb::ParseError& e) {
    const std::string what = e.what();
    if (what.find(" (in ") != std::string::npos) throw;
    throw pb::ParseError(what + " (in " + path + ")");
  }
}

TensorProto parse_tensor(const Field& msg, const std::string& path) {
  TensorProto t;
  for_fields(msg, path, [&](const Field& f) {
    switch (f.number) {
      case 1: pb::append_int64s(f, &t.dims, "TensorProto.dims"); break;
      case 2: t.data_type = int32(f, "TensorProto.data_type"); break;
      case 3: t.segmented = true; break;
      case 4: pb::append_floats(f, &t.float_data, "TensorProto.float_data"); break;
      case 5: pb::append_int64s(f, &t.int64_data, "TensorProto.int32_data"); break;
      case 7: pb::append_int64s(f, &t.int64_data, "TensorProto.int64_data"); break;
      case 8: t.name = str(f, "TensorProto.name"); break;
      case 9: t.raw_data = pb::as_bytes(f, "TensorProto.raw_data"); t.has_raw_data = true; break;
      case 10: pb::append_doubles(f, &t.double_data, "TensorProto.double_data"); break;
      case 14: t.external = pb::as_int64(f, "TensorProto.data_location") == 1; break;
      default: break;
    }
  });
  return t;
}

AttributeProto parse_attribute(const Field& msg, const std::string& path) {
  AttributeProto a;
  for_fields(msg, path, [&](const Field& f) {
    switch (f.number) {
      case 1: a.name = str(f, "AttributeProto.name"); break;
      case 2: a.f = pb::as_float(f, "AttributeProto.f"); a.has_f = true; break;
      case 3: a.i = pb::as_int64(f, "AttributeProto.i"); a.has_i = true; break;
      case 4: a.s = str(f, "AttributeProto.s"); a.has_s = true; break;
      case 5: a.t.push_back(parse_tensor(f, path + ".t")); break;
      case 6: pb::as_bytes(f, "AttributeProto.g"); a.has_graph = true; break;
      case 7: pb::append_floats(f, &a.floats, "AttributeProto.floats"); break;
      case 8: pb::append_int64s(f, &a.ints, "AttributeProto.ints"); break;
      case 20: a.type = int32(f, "AttributeProto.type"); break;
      case 21: a.ref_attr_name = str(f, "AttributeProto.ref_attr_name"); break;
      default: break;
    }
  });
  return a;
}

NodeProto parse_node(const Field& msg, const std::string& path) {
  NodeProto n;
  for_fields(msg, path, [&](const Field& f) {
    switch (f.number) {
      case 1: n.inputs.push_back(str(f, "NodeProto.input")); break;
      case 2: n.outputs.push_back(str(f, "NodeProto.output")); break;
      case 3: n.name = str(f, "NodeProto.name"); break;
      case 4: n.op_type = str(f, "NodeProto.op_type"); break;
      case 5: n.attributes.push_back(parse_attribute(f, path + ".attribute[" + std::to_string(n.attributes.size()) + "]")); break;
      case 7: n.domain = str(f, "NodeProto.domain"); break;
      default: break;
    }
  });
  return n;
}

void parse_shape(const Field& msg, const std::string& path, ValueInfoProto* v) {
  v->has_shape = true;
  for_fields(msg, path, [&](const Field& f) {
    if (f.number != 1) return;
    Dimension d;
    for_fields(f, path + ".dim", [&](const Field& g) {
      if (g.number == 1) {
        d.has_value = true;
        d.value = pb::as_int64(g, "Dimension.dim_value");
      } else if (g.number == 2) {
        d.param = str(g, "Dimension.dim_param");
      }
    });
    v->dims.push_back(std::move(d));
  });
}

ValueInfoProto parse_value_info(const Field& msg, const std::string& path) {
  ValueInfoProto v;
  for_fields(msg, path, [&](const Field& f) {
    if (f.number == 1) {
      v.name = str(f, "ValueInfoProto.name");
    } else if (f.number == 2) {  // TypeProto
      for_fields(f, path + ".type", [&](const Field& g) {
        if (g.number != 1) return;  // tensor_type only
        v.has_tensor_type = true;
        for_fields(g, path + ".type.tensor_type", [&](const Field& h) {
          if (h.number == 1) v.elem_type = int32(h, "TypeProto.Tensor.elem_type");
          else if (h.number == 2) parse_shape(h, path + ".type.tensor_type.shape", &v);
        });
      });
    }
  });
  return v;
}

GraphProto parse_graph(const Field& msg) {
  GraphProto g;
  const std::string path = "ModelProto.graph";
  for_fields(msg, path, [&](const Field& f) {
    switch (f.number) {
      case 1: g.nodes.push_back(parse_node(f, path + ".node[" + std::to_string(g.nodes.size()) + "]")); break;
      case 2: g.name = str(f, "GraphProto.name"); break;
      case 5: g.initializers.push_back(parse_tensor(f, path + ".initializer[" + std::to_string(g.initializers.size()) + "]")); break;
      case 11: g.inputs.push_back(parse_value_info(f, path + ".input[" + std::to_string(g.inputs.size()) + "]")); break;
      case 12: g.outputs.push_back(parse_value_info(f, path + ".output[" + std::to_string(g.outputs.size()) + "]")); break;
      case 15: ++g.sparse_initializers; break;
      default: break;
    }
  });
  return g;
}

}  // namespace

const char* data_type_name(std::int32_t type) {
  switch (type) {
    case 0: return "UNDEFINED";
    case kFloat: return "FLOAT";
    case kUint8: return "UINT8";
    case kInt8: return "INT8";
    case 4: return "UINT16";
    case 5: return "INT16";
    case kInt32: return "INT32";
    case kInt64: return "INT64";
    case 8: return "STRING";
    case 9: return "BOOL";
    case kFloat16: return "FLOAT16";
    case kDouble: return "DOUBLE";
    case 12: return "UINT32";
    case 13: return "UINT64";
    case 16: return "BFLOAT16";
    default: return "unknown type";
  }
}

ModelProto parse_model(std::string_view bytes) {
  ModelProto m;
  Reader r(bytes, 0);
  Field f;
  try {
    while (r.next(&f)) {
      switch (f.number) {
        case 1: m.ir_version = pb::as_int64(f, "ModelProto.ir_version"); break;
        case 2: m.producer_name = str(f, "ModelProto.producer_name"); break;
        case 3: m.producer_version = str(f, "ModelProto.producer_version"); break;
        case 7:
          if (m.has_graph) throw pb::ParseError("two ModelProto.graph fields at byte " + std::to_string(f.offset));
          m.graph = parse_graph(f);
          m.has_graph = true;
          break;
        case 8: {
          OpsetId id;
          for_fields(f, "ModelProto.opset_import", [&](const Field& g) {
            if (g.number == 1) id.domain = str(g, "OperatorSetIdProto.domain");
            else if (g.number == 2) id.version = pb::as_int64(g, "OperatorSetIdProto.version");
          });
          m.opsets.push_back(std::move(id));
          break;
        }
        case 25: ++m.functions; break;
        default: break;
      }
    }
  } catch (const pb::ParseError& e) {
    const std::string what = e.what();
    if (what.find(" (in ") != std::string::npos) throw;
    throw pb::ParseError(what + " (in ModelProto)");
  }
  return m;
}

}  // namespace rapl::graph::onnx
