// libFuzzer harness for the EULUMDAT reader (see fuzz_tm25_reader.cpp for the contract).
#include "fuzz_file.h"
#include "nearfield/error.h"
#include "nearfield/interchange/eulumdat.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string path = nearfield_fuzz::write_input(data, size, ".ldt");
    try {
        (void)nearfield::read_eulumdat(path);
    } catch (const nearfield::Error&) {
    }
    return 0;
}
