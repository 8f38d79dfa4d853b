// libFuzzer harness for the TM-25 ray file reader: any bytes must either read or raise a
// nearfield::Error (file, field, value, expectation), never crash, hang or allocate past
// what the file's size allows.
#include "fuzz_file.h"
#include "nearfield/error.h"
#include "nearfield/interchange/tm25.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string path = nearfield_fuzz::write_input(data, size, ".tm25ray");
    try {
        const nearfield::Tm25RaySet rays = nearfield::read_tm25(path);
        (void)nearfield::flux_rays(rays);
    } catch (const nearfield::Error&) {
    }
    return 0;
}
