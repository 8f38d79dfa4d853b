#include "nearfield/error.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace nearfield {

namespace {

// The length of the valid UTF-8 sequence starting at s[i] (a character of 2 to 4 bytes,
// not overlong, not a surrogate, at most U+10FFFF), or 0.
std::size_t utf8_length(const std::string& s, std::size_t i) {
    const auto b = [&](std::size_t k) { return static_cast<unsigned char>(s[k]); };
    const unsigned char c = b(i);
    std::size_t n = 0;
    unsigned char lo = 0x80, hi = 0xbf;  // the allowed range of the second byte
    if (c >= 0xc2 && c <= 0xdf)
        n = 2;
    else if (c >= 0xe0 && c <= 0xef)
        n = 3, lo = c == 0xe0 ? 0xa0 : 0x80, hi = c == 0xed ? 0x9f : 0xbf;
    else if (c >= 0xf0 && c <= 0xf4)
        n = 4, lo = c == 0xf0 ? 0x90 : 0x80, hi = c == 0xf4 ? 0x8f : 0xbf;
    if (n == 0 || i + n > s.size() || b(i + 1) < lo || b(i + 1) > hi) return 0;
    for (std::size_t k = 2; k < n; ++k)
        if (b(i + k) < 0x80 || b(i + k) > 0xbf) return 0;
    return n;
}

}  // namespace

std::string printable_text(const std::string& text) {
    std::string out;
    out.reserve(text.size());
    for (std::size_t i = 0; i < text.size();) {
        const auto c = static_cast<unsigned char>(text[i]);
        if (c >= 0x20 && c < 0x7f) {
            out += char(c), ++i;
            continue;
        }
        if (const std::size_t n = c >= 0x80 ? utf8_length(text, i) : 0) {
            out.append(text, i, n), i += n;
            continue;
        }
        char esc[8];
        std::snprintf(esc, sizeof esc, "\\x%02x", c);
        out += esc, ++i;
    }
    return out;
}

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

// The parts are made printable first: a found value quoted from a binary file, or a file
// name that is not UTF-8, would otherwise put raw bytes on a terminal and make the message
// undecodable as text (Python raised UnicodeDecodeError instead of the error).
Error::Error(const std::string& message, std::string file, std::string field, std::string expected,
             std::string found)
    : Error(std::string(), message, std::move(file), std::move(field), std::move(expected),
            std::move(found)) {}

Error::Error(const std::string& kind, const std::string& message, std::string file,
             std::string field, std::string expected, std::string found)
    : std::runtime_error((kind.empty() ? std::string() : kind + ": ") +
                         compose(message, printable_text(file), printable_text(field),
                                 printable_text(expected), printable_text(found))),
      m_file(printable_text(file)),
      m_field(printable_text(field)),
      m_expected(printable_text(expected)),
      m_found(printable_text(found)) {}

std::string message_number(double v) {
    char buf[40];
    for (int prec = 6; prec <= 17; ++prec) {
        std::snprintf(buf, sizeof buf, "%.*g", prec, v);
        if (!std::isfinite(v) || std::strtod(buf, nullptr) == v) break;
    }
    return buf;
}

}  // namespace nearfield
