// What the stage-library tests share: a participant's options on the test's
// domain, and the stamps a producer puts on a sample it writes.
#pragma once

#include <cstdint>

#include "stance/bus/bus.hpp"
#include "stance/bus/stamps.hpp"

namespace stance::nodes::testing {

/// Options of a test participant named `name` on `domain`.
inline bus::BusOptions BusOn(int domain, const char* name) {
  bus::BusOptions o;
  o.domain = domain;
  o.name = name;
  return o;
}

/// Header `h` as producer `from` (instance `instance`) writes tick `tick`:
/// started, its instance stamped, published now.
inline void StampFrom(msg::TickHeader& h, std::uint64_t tick, bus::Stage from,
                      std::uint32_t instance) {
  bus::BeginTick(h, tick, 1e-3 * static_cast<double>(tick));
  h.instance()[static_cast<std::size_t>(from)] = instance;
  bus::StampPublished(h, from);
}

}  // namespace stance::nodes::testing
