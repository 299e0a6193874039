// The testbed YAML loader: any file gives a TestbedConfig or a clear error
// (TestbedError / std::runtime_error naming the file), never a crash.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "fuzz_support.hpp"
#include "testbed/testbed_config.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const mint::fuzz::ScratchFile file(".yaml");
  const std::string& path = file.write(data, size);
  try {
    (void)mint::testbed::load_testbed(path);
  } catch (const std::exception& e) {
    // A refusal must say which file it is about.
    if (std::string(e.what()).find(path) == std::string::npos) {
      std::fprintf(stderr, "%s error that does not name the file: %s\n", "testbed", e.what());
      __builtin_trap();
    }
  }
  return 0;
}
