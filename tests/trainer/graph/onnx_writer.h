#pragma once
// Test helper: writes small ONNX models (protobuf wire format by hand) so the importer's ops
// beyond the fixture's (BatchNormalization, Gemm, Identity, Constant, Reshape, bias Add) and
// its error paths can be checked, also against OpenCV DNN.
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace rapl::graph::test_util {

class Proto {
 public:
  void varint(std::uint64_t v) {
    while (v >= 0x80) {
      out_ += static_cast<char>((v & 0x7F) | 0x80);
      v >>= 7;
    }
    out_ += static_cast<char>(v);
  }
  void key(std::uint32_t field, std::uint32_t wire) { varint((std::uint64_t{field} << 3) | wire); }
  void int_field(std::uint32_t field, std::int64_t v) {
    key(field, 0);
    varint(static_cast<std::uint64_t>(v));
  }
  void float_field(std::uint32_t field, float v) {
    key(field, 5);
    char b[4];
    std::memcpy(b, &v, 4);
    out_.append(b, 4);
  }
  void bytes_field(std::uint32_t field, const std::string& v) {
    key(field, 2);
    varint(v.size());
    out_ += v;
  }
  void message(std::uint32_t field, const Proto& m) { bytes_field(field, m.out_); }
  const std::string& bytes() const { return out_; }

 private:
  std::string out_;
};

struct Attr {
  std::string name;
  int type = 0;  // AttributeProto.AttributeType
  std::int64_t i = 0;
  float f = 0;
  std::vector<std::int64_t> ints;
  std::string s;
  static Attr Int(std::string n, std::int64_t v) { return {std::move(n), 2, v, 0, {}, {}}; }
  static Attr Float(std::string n, float v) { return {std::move(n), 1, 0, v, {}, {}}; }
  static Attr Ints(std::string n, std::vector<std::int64_t> v) { return {std::move(n), 7, 0, 0, std::move(v), {}}; }
  static Attr Str(std::string n, std::string v) { return {std::move(n), 3, 0, 0, {}, std::move(v)}; }
};

inline Proto tensor_proto(const std::string& name, const std::vector<std::int64_t>& dims, const std::vector<float>& v,
                          bool raw) {
  Proto t;
  for (std::int64_t d : dims) t.int_field(1, d);
  t.int_field(2, 1);  // FLOAT
  if (raw) {
    t.bytes_field(9, std::string(reinterpret_cast<const char*>(v.data()), v.size() * 4));
  } else {
    std::string b(reinterpret_cast<const char*>(v.data()), v.size() * 4);
    t.bytes_field(4, b);
  }
  t.bytes_field(8, name);
  return t;
}

class OnnxWriter {
 public:
  void initializer(const std::string& name, const std::vector<std::int64_t>& dims, const std::vector<float>& v,
                   bool raw = true) {
    graph_.message(5, tensor_proto(name, dims, v, raw));
  }
  void initializer_int64(const std::string& name, const std::vector<std::int64_t>& dims,
                         const std::vector<std::int64_t>& v) {
    Proto t;
    for (std::int64_t d : dims) t.int_field(1, d);
    t.int_field(2, 7);  // INT64
    t.bytes_field(9, std::string(reinterpret_cast<const char*>(v.data()), v.size() * 8));
    t.bytes_field(8, name);
    graph_.message(5, t);
  }
  void node(const std::string& op_type, const std::vector<std::string>& inputs,
            const std::vector<std::string>& outputs, const std::string& name, const std::vector<Attr>& attrs = {}) {
    Proto n;
    for (const auto& i : inputs) n.bytes_field(1, i);
    for (const auto& o : outputs) n.bytes_field(2, o);
    n.bytes_field(3, name);
    n.bytes_field(4, op_type);
    for (const Attr& a : attrs) {
      Proto p;
      p.bytes_field(1, a.name);
      if (a.type == 1) p.float_field(2, a.f);
      if (a.type == 2) p.int_field(3, a.i);
      if (a.type == 3) p.bytes_field(4, a.s);
      if (a.type == 7)
        for (std::int64_t v : a.ints) p.int_field(8, v);
      p.int_field(20, a.type);
      n.message(5, p);
    }
    graph_.message(1, n);
  }
  // A Constant node holding a tensor.
  void constant(const std::string& output, const std::vector<std::int64_t>& dims, const std::vector<float>& v) {
    Proto n;
    n.bytes_field(2, output);
    n.bytes_field(3, output + "_node");
    n.bytes_field(4, "Constant");
    Proto a;
    a.bytes_field(1, "value");
    a.message(5, tensor_proto(output, dims, v, true));
    a.int_field(20, 4);
    n.message(5, a);
    graph_.message(1, n);
  }
  // dims: a negative value stands for a symbolic dimension.
  void input(const std::string& name, const std::vector<std::int64_t>& dims, int elem_type = 1) {
    graph_.message(11, value_info(name, dims, elem_type));
  }
  void output(const std::string& name, const std::vector<std::int64_t>& dims) {
    graph_.message(12, value_info(name, dims, 1));
  }
  std::string model(int opset = 13) const {
    Proto m;
    m.int_field(1, 8);
    m.bytes_field(2, "rapl-test");
    Proto g = graph_;
    g.bytes_field(2, "test-graph");
    m.message(7, g);
    Proto o;
    o.bytes_field(1, "");
    o.int_field(2, opset);
    m.message(8, o);
    return m.bytes();
  }

 private:
  static Proto value_info(const std::string& name, const std::vector<std::int64_t>& dims, int elem_type) {
    Proto shape;
    for (std::int64_t d : dims) {
      Proto dim;
      if (d >= 0) dim.int_field(1, d);
      else dim.bytes_field(2, "batch");
      shape.message(1, dim);
    }
    Proto tensor;
    tensor.int_field(1, elem_type);
    tensor.message(2, shape);
    Proto type;
    type.message(1, tensor);
    Proto v;
    v.bytes_field(1, name);
    v.message(2, type);
    return v;
  }
  Proto graph_;
};

}  // namespace rapl::graph::test_util
