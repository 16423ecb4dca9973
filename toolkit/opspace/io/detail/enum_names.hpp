#pragma once
// Internal: the text names of an enum, written once as a table. toString and parse are both
// read from it, and a parse error lists every name:
//   constexpr EnumName<ForceSplit> kForceSplitNames[] = {{ForceSplit::MinimumEffort, "minimum-effort"},
//                                                         {ForceSplit::EqualSplit, "equal"}};
//   nameOf(kForceSplitNames, s);                           // "equal"
//   parseName(kForceSplitNames, text, "force split");      // BadInput: unknown force split 'x'
//                                                          //   (expected minimum-effort or equal)

#include <cstddef>
#include <string>

#include <opspace/errors.hpp>

namespace opspace::detail {

template <class E>
struct EnumName {
  E value;
  const char* name;
};

template <class E, std::size_t N>
const char* nameOf(const EnumName<E> (&table)[N], E value) {
  for (const auto& e : table)
    if (e.value == value) return e.name;
  return "?";
}

/// "a", "a or b", "a, b or c".
template <class E, std::size_t N>
std::string nameList(const EnumName<E> (&table)[N]) {
  std::string list;
  for (std::size_t i = 0; i < N; ++i) list += (i == 0 ? "" : i + 1 == N ? " or " : ", ") + std::string(table[i].name);
  return list;
}

/// Throws BadInput "unknown <what> '<text>' (expected <names>)".
template <class E, std::size_t N>
E parseName(const EnumName<E> (&table)[N], const std::string& text, const std::string& what) {
  for (const auto& e : table)
    if (text == e.name) return e.value;
  throw BadInput("unknown " + what + " '" + text + "' (expected " + nameList(table) + ")");
}

}  // namespace opspace::detail
