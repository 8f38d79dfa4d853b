#include "nearfield/utc_time.h"

#include <ctime>

namespace nearfield {

std::string utc_now(const char* format) {
    const std::time_t t = std::time(nullptr);
    std::tm tm{};
    gmtime_r(&t, &tm);
    char b[64];
    const std::size_t n = std::strftime(b, sizeof b, format, &tm);
    return std::string(b, n);
}

}  // namespace nearfield
