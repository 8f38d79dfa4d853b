#include "nearfield/error.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace nearfield {

std::string Error::compose(const std::string& message, const std::string& file,
                           const std::string& field, const std::string& expected,
                           const std::string& found) {
    std::string out;
    if (!file.empty()) out += "file '" + file + "': ";
    if (!field.empty()) out += "field '" + field + "': ";
    out += message;
    if (!expected.empty()) out += ": expected " + expected;
    if (!found.empty()) out += (expected.empty() ? ": found " : ", found ") + found;
    return out;
}

Error::Error(const std::string& message, std::string file, std::string field, std::string expected,
             std::string found)
    : std::runtime_error(compose(message, file, field, expected, found)),
      m_file(std::move(file)),
      m_field(std::move(field)),
      m_expected(std::move(expected)),
      m_found(std::move(found)) {}

Error::Error(const std::string& kind, const std::string& message, std::string file,
             std::string field, std::string expected, std::string found)
    : std::runtime_error(kind + ": " + compose(message, file, field, expected, found)),
      m_file(std::move(file)),
      m_field(std::move(field)),
      m_expected(std::move(expected)),
      m_found(std::move(found)) {}

std::string message_number(double v) {
    char buf[40];
    for (int prec = 6; prec <= 17; ++prec) {
        std::snprintf(buf, sizeof buf, "%.*g", prec, v);
        if (!std::isfinite(v) || std::strtod(buf, nullptr) == v) break;
    }
    return buf;
}

}  // namespace nearfield
