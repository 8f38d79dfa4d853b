#pragma once
/// \file error.h
/// The one exception hierarchy of nearfield. Library code throws these; only a
/// program's main() turns them into exit codes (a library must never exit or abort:
/// it would kill a Python interpreter hosting it).

#include <stdexcept>
#include <string>

namespace nearfield {

/// Base class of every error nearfield throws. Carries the file (may be empty), the
/// field that was wrong (may be empty), what was expected and what was found, and a
/// full human-readable message in what(), the parts printable UTF-8 (printable_text).
class Error : public std::runtime_error {
  public:
    Error(const std::string& message, std::string file = {}, std::string field = {},
          std::string expected = {}, std::string found = {});
    /// Same, with a leading kind ("BadValue") before the composed message.
    Error(const std::string& kind, const std::string& message, std::string file, std::string field,
          std::string expected, std::string found);

    const std::string& file() const noexcept { return m_file; }
    const std::string& field() const noexcept { return m_field; }
    const std::string& expected() const noexcept { return m_expected; }
    const std::string& found() const noexcept { return m_found; }

    /// Compose "file 'F': field 'X': message: expected E, found V" from the parts that
    /// are present.
    static std::string compose(const std::string& message, const std::string& file,
                               const std::string& field, const std::string& expected,
                               const std::string& found);

  private:
    std::string m_file, m_field, m_expected, m_found;
};

/// `text` as messages show it: printable ASCII and valid UTF-8 kept, every other byte
/// (control characters, bytes of a binary file) written as \xNN. The file, field, expected
/// and found of every Error pass through it.
std::string printable_text(const std::string& text);

/// A number as messages show it: the shortest decimal that reads back as the same double
/// (0.0455, not 0.045499999999999999; 1e+308, not 309 digits; 2.5, not 2.500000).
std::string message_number(double v);

/// A caller passed a value outside a function's documented domain.
class InvalidArgument : public Error {
  public:
    InvalidArgument(const std::string& field, const std::string& expected, const std::string& found)
        : Error("invalid argument", {}, field, expected, found) {}
};

}  // namespace nearfield
