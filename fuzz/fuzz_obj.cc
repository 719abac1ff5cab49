// Wavefront OBJ (model/obj_reader.h), with the group queries MakeHuman loading makes.

#include "fuzz/fuzz_files.h"
#include "model/obj_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = bodies::fuzz::WriteFile("mesh.obj", bodies::fuzz::AsText(data, size));
  bodies::fuzz::ExpectOnlyInputErrors([&] {
    const bodies::ObjMesh mesh = bodies::ReadObj(path);
    for (int g = 0; g < static_cast<int>(mesh.group_names.size()); ++g) (void)mesh.GroupVertices(g);
  });
  return 0;
}
