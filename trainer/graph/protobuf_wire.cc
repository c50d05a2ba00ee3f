#include "trainer/graph/protobuf_wire.h"

#include <bit>
#include <cstring>

namespace rapl::graph::pb {
namespace {

static_assert(std::endian::native == std::endian::little, "protobuf fixed-width values are little-endian");

[[noreturn]] void fail(std::size_t offset, const std::string& what) {
  throw ParseError(what + " at byte " + std::to_string(offset));
}

std::string wire_name(WireType w) {
  switch (w) {
    case kVarint: return "varint";
    case kFixed64: return "fixed64";
    case kLen: return "length-delimited";
    case kFixed32: return "fixed32";
  }
  return "?";
}

[[noreturn]] void wrong_wire(const Field& f, const char* what) {
  fail(f.offset, std::string("field ") + what + " (" + std::to_string(f.number) + ") has unexpected wire type " +
                     wire_name(f.wire));
}

std::uint64_t read_varint(std::string_view data, std::size_t* pos, std::size_t base) {
  std::uint64_t v = 0;
  for (int shift = 0; shift < 64; shift += 7) {
    if (*pos >= data.size()) fail(base + *pos, "truncated varint");
    const auto b = static_cast<std::uint8_t>(data[(*pos)++]);
    v |= static_cast<std::uint64_t>(b & 0x7F) << shift;
    if ((b & 0x80) == 0) return v;
  }
  fail(base + *pos, "varint longer than 10 bytes");
}

}  // namespace

std::uint64_t Reader::varint() { return read_varint(data_, &pos_, base_); }

bool Reader::next(Field* f) {
  if (pos_ >= data_.size()) return false;
  const std::size_t start = pos_;
  const std::uint64_t key = varint();
  const std::uint64_t number = key >> 3;
  const auto wire = static_cast<std::uint32_t>(key & 7);
  if (number == 0 || number > 0x1FFFFFFF) fail(base_ + start, "invalid field number " + std::to_string(number));
  f->number = static_cast<std::uint32_t>(number);
  f->bytes = {};
  f->value = 0;
  switch (wire) {
    case kVarint:
      f->wire = kVarint;
      f->offset = base_ + pos_;
      f->value = varint();
      return true;
    case kFixed64:
      f->wire = kFixed64;
      f->offset = base_ + pos_;
      if (data_.size() - pos_ < 8) fail(base_ + pos_, "truncated fixed64 field " + std::to_string(number));
      std::memcpy(&f->value, data_.data() + pos_, 8);
      pos_ += 8;
      return true;
    case kFixed32: {
      f->wire = kFixed32;
      f->offset = base_ + pos_;
      if (data_.size() - pos_ < 4) fail(base_ + pos_, "truncated fixed32 field " + std::to_string(number));
      std::uint32_t v = 0;
      std::memcpy(&v, data_.data() + pos_, 4);
      f->value = v;
      pos_ += 4;
      return true;
    }
    case kLen: {
      f->wire = kLen;
      const std::uint64_t len = varint();
      f->offset = base_ + pos_;
      if (len > data_.size() - pos_)
        fail(base_ + pos_, "field " + std::to_string(number) + " claims " + std::to_string(len) + " bytes, only " +
                               std::to_string(data_.size() - pos_) + " remain (truncated or corrupt)");
      f->bytes = data_.substr(pos_, static_cast<std::size_t>(len));
      pos_ += static_cast<std::size_t>(len);
      return true;
    }
    default:
      fail(base_ + start, "unsupported wire type " + std::to_string(wire) + " (field " + std::to_string(number) + ")");
  }
}

std::string_view as_bytes(const Field& f, const char* what) {
  if (f.wire != kLen) wrong_wire(f, what);
  return f.bytes;
}

std::int64_t as_int64(const Field& f, const char* what) {
  if (f.wire != kVarint) wrong_wire(f, what);
  return static_cast<std::int64_t>(f.value);
}

float as_float(const Field& f, const char* what) {
  if (f.wire != kFixed32) wrong_wire(f, what);
  const auto bits = static_cast<std::uint32_t>(f.value);
  return std::bit_cast<float>(bits);
}

void append_int64s(const Field& f, std::vector<std::int64_t>* out, const char* what) {
  if (f.wire == kVarint) {
    out->push_back(static_cast<std::int64_t>(f.value));
    return;
  }
  if (f.wire != kLen) wrong_wire(f, what);
  std::size_t pos = 0;
  while (pos < f.bytes.size()) out->push_back(static_cast<std::int64_t>(read_varint(f.bytes, &pos, f.offset)));
}

void append_floats(const Field& f, std::vector<float>* out, const char* what) {
  if (f.wire == kFixed32) {
    out->push_back(as_float(f, what));
    return;
  }
  if (f.wire != kLen) wrong_wire(f, what);
  if (f.bytes.size() % 4 != 0) fail(f.offset, std::string("packed floats of ") + what + " not a multiple of 4 bytes");
  const std::size_t n = f.bytes.size() / 4;
  const std::size_t old = out->size();
  out->resize(old + n);
  std::memcpy(out->data() + old, f.bytes.data(), n * 4);
}

void append_doubles(const Field& f, std::vector<double>* out, const char* what) {
  if (f.wire == kFixed64) {
    out->push_back(std::bit_cast<double>(f.value));
    return;
  }
  if (f.wire != kLen) wrong_wire(f, what);
  if (f.bytes.size() % 8 != 0) fail(f.offset, std::string("packed doubles of ") + what + " not a multiple of 8 bytes");
  const std::size_t n = f.bytes.size() / 8;
  const std::size_t old = out->size();
  out->resize(old + n);
  std::memcpy(out->data() + old, f.bytes.data(), n * 8);
}

}  // namespace rapl::graph::pb
