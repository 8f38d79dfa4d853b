// libFuzzer harness for the .nfl reader: any byte string must either validate or raise a
// nearfield::FormatError, never crash, hang or leak. Both entry points: the in-memory
// checker (`nearfield check`'s core, the whole array decoded) and the streaming validation
// of verify_nfl (rows decoded in bands), which must agree on every input. Limits are small
// so the fuzzer's memory cap is never the thing that stops it.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "fuzz_file.h"
#include "nearfield/format/nfl_io.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    nearfield::ReadLimits limits;
    limits.max_coefficients = 1u << 20;
    limits.max_bytes = 8u << 20;
    bool in_memory = false, streamed = false;
    try {
        nearfield::check_nfl_bytes(data, size, "fuzz-input", limits);
        in_memory = true;
    } catch (const nearfield::FormatError&) {
    }
    const std::string path = nearfield_fuzz::write_input(data, size, ".nfl");
    try {
        nearfield::verify_nfl(path, limits);
        streamed = true;
    } catch (const nearfield::FormatError&) {
    }
    if (in_memory != streamed) std::abort();  // the two validations disagree
    return 0;
}
