// libFuzzer harness for the scene parser (src/io/scene.*): any text is a scene or a SceneError,
// and a scene it accepts formats to a text that parses again. Anything else (another exception,
// a sanitizer report, a hang) is a finding. Built with -DFLOCSIM_FUZZ=ON (scripts/fuzz.sh).
#include <cstddef>
#include <cstdint>
#include <string>

#include "io/scene.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  flocsim::Scene scene;
  try {
    scene = flocsim::parse_scene(text, "fuzz.toml");
  } catch (const flocsim::SceneError&) {
    return 0;
  }
  (void)flocsim::parse_scene(flocsim::format_scene(scene), "formatted.toml");
  return 0;
}
