// StableId: a typed id handed out in order and never reused (bodies, pulls), so that an id kept past its object's end names nothing.
#pragma once

#include <compare>
#include <cstdint>

namespace ftasim::engine {

// One type per kind of object (Tag), so that ids of different kinds never mix; -1 is no object.
template <class Tag>
struct StableId {
  std::int32_t value = -1;
  constexpr bool valid() const { return value >= 0; }
  friend constexpr auto operator<=>(StableId, StableId) = default;
};

}  // namespace ftasim::engine
