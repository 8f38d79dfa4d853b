// libFuzzer harness for the acquisition manifest reader (see fuzz_tm25_reader.cpp for the
// contract). The images it names are not opened: that is the converter's step.
#include "fuzz_file.h"
#include "nearfield/error.h"
#include "nearfield/manifest.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string path = nearfield_fuzz::write_input(data, size, ".json");
    try {
        (void)nearfield::read_manifest(path);
    } catch (const nearfield::Error&) {
    }
    return 0;
}
