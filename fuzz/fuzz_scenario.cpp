// libFuzzer harness for the scenario loader: any input must either parse into a validated
// Scenario or raise armplan::Error; a crash, a hang, a sanitizer report or any other exception
// is a bug. Build with scripts/fuzz.sh (clang, -fsanitize=fuzzer,address,undefined).
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "armplan/error.hpp"
#include "armplan/scenario/scenario.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > 64 * 1024) return 0;  // scenario files are small; keep iterations fast
  try {
    const armplan::Scenario s = armplan::parseScenario(
        std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.yaml");
    (void)s;
  } catch (const armplan::Error&) {
  }
  return 0;
}
