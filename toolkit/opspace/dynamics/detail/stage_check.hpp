#pragma once
#include <Simbody.h>

#include <stdexcept>
#include <string>

namespace opspace {

/// Throws std::logic_error naming the function and both stages when `state` is realized below
/// `required` (Simbody would otherwise throw a less specific message, or return stale data).
inline void requireStage(const SimTK::State& state, SimTK::Stage required, const char* who) {
  if (state.getSystemStage() < required)
    throw std::logic_error(std::string(who) + " needs the state realized to Stage::" +
                           required.getName() + "; it is at Stage::" +
                           state.getSystemStage().getName());
}

}  // namespace opspace
