// libFuzzer harness for the .nfl reader: any byte string must either validate or raise a
// nearfield::FormatError, never crash, hang or leak. Limits are small so the fuzzer's
// memory cap is never the thing that stops it.
#include <cstddef>
#include <cstdint>

#include "nearfield/format/nfl_io.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    nearfield::ReadLimits limits;
    limits.max_coefficients = 1u << 20;
    limits.max_bytes = 8u << 20;
    try {
        nearfield::check_nfl_bytes(data, size, "fuzz-input", limits);
    } catch (const nearfield::FormatError&) {
    }
    return 0;
}
