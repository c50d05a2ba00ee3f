#pragma once
/// @file
/// Enum <-> name tables of the simulated worlds (tasks, embodiments, robots): one lookup in
/// either direction, and a parse error that lists the valid names.
#include <array>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace rapl::sim {

template <typename E, std::size_t N>
using NameTable = std::array<std::pair<E, std::string_view>, N>;

/// The names of a table, in its order.
template <typename E, std::size_t N>
std::vector<std::string> names_of(const NameTable<E, N>& table) {
  std::vector<std::string> out;
  for (const auto& entry : table) out.emplace_back(entry.second);
  return out;
}

/// The name of a value. @throws std::logic_error for a value the table lacks (a programming
/// error: every enumerator has a row), naming `what`.
template <typename E, std::size_t N>
std::string_view name_of(const NameTable<E, N>& table, E value, std::string_view what) {
  for (const auto& [v, name] : table)
    if (v == value) return name;
  throw std::logic_error("unknown " + std::string(what) + " value");
}

/// The value of a name. @throws std::invalid_argument "unknown <what> '<name>' (valid: a, b)".
template <typename E, std::size_t N>
E parse_name(const NameTable<E, N>& table, std::string_view name, std::string_view what) {
  for (const auto& [v, n] : table)
    if (n == name) return v;
  std::string valid;
  for (const auto& entry : table) valid += (valid.empty() ? "" : ", ") + std::string(entry.second);
  throw std::invalid_argument("unknown " + std::string(what) + " '" + std::string(name) + "' (valid: " + valid + ")");
}

}  // namespace rapl::sim
