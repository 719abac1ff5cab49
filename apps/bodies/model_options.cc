#include "apps/bodies/commands.h"

namespace bodies::app {

void AddModelOptions(CLI::App& command, ModelOptions& options, bool with_shape) {
  command.add_option("--model", options.spec, "Body model: 'default' or 'makehuman:DIR'")
      ->capture_default_str();
  command.add_option("--basis", options.basis,
                     "Blendshape basis (MakeHuman: 'macro' or 'macro+measure')");
  if (with_shape) {
    // One NAME=VALUE per --shape, repeated for several weights.
    command
        .add_option("--shape", options.shape,
                    "Blendshape weight NAME=VALUE, VALUE in [0, 1]; repeat for several")
        ->allow_extra_args(false);
  }
}

}  // namespace bodies::app
