// Waiting for a condition in the DDS tests: polled every millisecond, at
// most `seconds`; true when it held (a test then asserts on it, so a sample
// that never comes fails the test instead of hanging it).
#pragma once

#include <chrono>
#include <thread>

namespace stance::testing {

template <class Predicate>
bool WaitFor(Predicate done, double seconds) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end) {
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return done();
}

/// Whether `reader` (a bus::Reader) knows at least `writers` writers: the
/// reader's side of a match. The control topics are best effort, and a
/// reader drops what a writer sent before it knew that writer, so a test
/// that writes once waits for this as well as for the writer's side
/// (Writer::matched(), StageOutput::downstream()).
template <class Reader>
bool KnowsWriters(const Reader& reader, int writers = 1) {
  return reader.counters().matched_writers.load() >= writers;
}

}  // namespace stance::testing
