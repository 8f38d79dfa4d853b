#include "nearfield/error.h"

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

Error::Error(const std::string& message, std::string file, std::string field,
             std::string expected, std::string found)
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

}  // namespace nearfield
