// libFuzzer: a stand config (stance-stand --config, the estimator's,
// actuation's and the simulator's --robot). Anything wrong must be a
// ConfigError naming the key; nothing else may escape.
#include <cstddef>
#include <cstdint>
#include <string>

#include "stance/config/stand_config.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    stance::config::ParseStandConfig(text, "fuzz.json", "/nonexistent");
  } catch (const stance::config::ConfigError&) {
  }
  return 0;
}
