// The fit's configuration file (pipeline/fit_settings.h LoadFitConfig).

#include <nlohmann/json.hpp>

#include "fuzz/fuzz_files.h"
#include "pipeline/fit_settings.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = bodies::fuzz::WriteFile("config.json", bodies::fuzz::AsText(data, size));
  bodies::fuzz::ExpectOnlyInputErrors([&] {
    bodies::FitSettings settings;
    bodies::LoadFitConfig(path, &settings);
    (void)bodies::FitConfigJson(settings);
  });
  return 0;
}
