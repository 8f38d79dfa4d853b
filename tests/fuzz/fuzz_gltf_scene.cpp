// libFuzzer harness for the glTF scene loader (tinygltf plus our accessor reader; see
// fuzz_tm25_reader.cpp for the contract). Inputs that start with the GLB magic are read as
// binary glTF, the rest as JSON glTF.
#include <cstring>

#include "fuzz_file.h"
#include "nearfield/error.h"
#include "nearfield/renderer/scene.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const bool glb = size >= 4 && std::memcmp(data, "glTF", 4) == 0;
    const std::string path = nearfield_fuzz::write_input(data, size, glb ? ".glb" : ".gltf");
    try {
        (void)nearfield::load_gltf(path);
    } catch (const nearfield::Error&) {
    }
    return 0;
}
