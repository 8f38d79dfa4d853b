// The test program's switch for the light field's portable evaluation path: ctest runs the
// [light_field] tests a second time with NEARFIELD_SCALAR=1 (tests/CMakeLists.txt). The
// environment is read here, by the test program; the library takes the setting through
// set_portable_evaluation() only.
#include <catch2/catch.hpp>
#include <cstdlib>
#include <string>

#include "nearfield/light_field.h"

namespace {

const bool g_portable_forced = [] {
    const char* v = std::getenv("NEARFIELD_SCALAR");
    const bool on = v && std::string(v) == "1";
    if (on) nearfield::set_portable_evaluation(true);
    return on;
}();

}  // namespace

TEST_CASE("light field: the evaluation path is the one asked for", "[light_field]") {
    if (g_portable_forced) {
        CHECK_FALSE(nearfield::avx2_evaluation());
    } else {
        // The switch works both ways, from any state.
        const bool before = nearfield::avx2_evaluation();
        nearfield::set_portable_evaluation(true);
        CHECK_FALSE(nearfield::avx2_evaluation());
        nearfield::set_portable_evaluation(false);
        CHECK(nearfield::avx2_evaluation() == before);
        // On x86-64 with AVX2 and FMA (every machine this project runs on), the default is
        // the vector path.
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
        CHECK(before == (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")));
#endif
    }
}
