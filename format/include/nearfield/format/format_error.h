#pragma once
/// \file format_error.h
/// Errors of the .nfl reader and writer: a named code, plus the file, the field, and what
/// was expected against what was found (all in what()).

#include <string>

#include "nearfield/error.h"

namespace nearfield {

/// What went wrong with a .nfl file. Names are stable: tests and tools match them.
enum class FormatErrorCode {
    Io,                  ///< the file could not be opened, read or written
    NotExr,              ///< empty file or no OpenEXR magic number
    UnsupportedLayout,   ///< OpenEXR, but tiled, deep or multi-part
    HeaderParse,         ///< the OpenEXR header could not be parsed (truncated or corrupt)
    UnsupportedVersion,  ///< nearfield.version is not a version this library reads
    MissingAttribute,    ///< a required nearfield.* attribute is absent
    WrongType,           ///< an attribute has the wrong OpenEXR type
    UnknownAttribute,    ///< a nearfield.* attribute this version does not define
    BadValue,            ///< an attribute or coefficient value outside its domain
    SizeLimit,           ///< declared sizes overflow or exceed the configured limits
    SizeMismatch,        ///< declared sizes disagree with each other or with the file size
    ChannelMismatch,     ///< the EXR channels disagree with nearfield.channels
    CorruptData,         ///< the pixel data could not be decoded
    ChecksumMismatch,    ///< the coefficient data does not match nearfield.checksum
};

/// Stable name of a code, e.g. "ChecksumMismatch".
const char* to_string(FormatErrorCode code) noexcept;

/// Thrown by the .nfl reader, validator and writer.
class FormatError : public Error {
  public:
    FormatError(FormatErrorCode code, const std::string& message, const std::string& file,
                const std::string& field = {}, const std::string& expected = {},
                const std::string& found = {});
    FormatErrorCode code() const noexcept { return m_code; }

  private:
    FormatErrorCode m_code;
};

}  // namespace nearfield
