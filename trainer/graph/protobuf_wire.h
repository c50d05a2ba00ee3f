#pragma once
/// @file
/// A minimal, bounds-checked reader of the protobuf wire format (varints, fixed32/64 and
/// length-delimited fields), enough to decode ONNX files without a protobuf dependency.
///
///   rapl::graph::pb::Reader r(bytes, /*base_offset=*/0);
///   rapl::graph::pb::Field f;
///   while (r.next(&f)) { if (f.number == 7 && f.wire == pb::kLen) parse_graph(f.bytes); }
///
/// Every malformed input (truncated varint or field, length past the end, group wire types)
/// throws pb::ParseError with the absolute byte offset; nothing is read out of bounds.
#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace rapl::graph::pb {

class ParseError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum WireType : std::uint32_t { kVarint = 0, kFixed64 = 1, kLen = 2, kFixed32 = 5 };

struct Field {
  std::uint32_t number = 0;
  WireType wire = kVarint;
  std::uint64_t value = 0;   ///< kVarint, kFixed64 and kFixed32 (zero-extended)
  std::string_view bytes;    ///< kLen
  std::size_t offset = 0;    ///< absolute offset of the payload (for messages)
};

class Reader {
 public:
  /// `base_offset`: where `data` starts in the whole file, so errors give absolute offsets.
  explicit Reader(std::string_view data, std::size_t base_offset = 0) : data_(data), base_(base_offset) {}
  /// Reads the next field. @return false at the end. @throws ParseError if malformed.
  bool next(Field* field);

 private:
  std::uint64_t varint();
  std::string_view data_;
  std::size_t base_;
  std::size_t pos_ = 0;
};

/// Field payload views. @throws ParseError on a wire type the field cannot have.
std::string_view as_bytes(const Field& f, const char* what);
std::int64_t as_int64(const Field& f, const char* what);
float as_float(const Field& f, const char* what);
/// Repeated scalar fields, packed or not: append one field's values.
void append_int64s(const Field& f, std::vector<std::int64_t>* out, const char* what);
void append_floats(const Field& f, std::vector<float>* out, const char* what);
void append_doubles(const Field& f, std::vector<double>* out, const char* what);

}  // namespace rapl::graph::pb
