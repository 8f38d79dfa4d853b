// Embree's errors become exceptions (plugins/common/embree_device.h): the error callback
// cannot throw, so it records; check() throws the recorded error with the step's name.
#include <embree3/rtcore.h>

#include <catch2/catch.hpp>

#include "embree_device.h"

using nearfield::detail::EmbreeDevice;

TEST_CASE("embree: an error Embree reports is thrown by check(), naming the step and the code",
          "[renderer][embree][hostile]") {
    EmbreeDevice device(nullptr);
    CHECK_NOTHROW(device.check("nothing yet"));
    // A geometry type Embree does not have: it reports an error and returns no geometry.
    RTCGeometry g = rtcNewGeometry(device.get(), RTCGeometryType(12345));
    CHECK(g == nullptr);
    CHECK_THROWS_WITH(device.check("making a geometry of no known type"),
                      Catch::Contains("Embree failed") &&
                          Catch::Contains("making a geometry of no known type") &&
                          Catch::Contains("RTC_ERROR_"));
    // Reported once: the next check starts clean.
    CHECK_NOTHROW(device.check("after the error"));
}
