#include "nearfield/format/format_error.h"

namespace nearfield {

const char* to_string(FormatErrorCode code) noexcept {
    switch (code) {
        case FormatErrorCode::Io:
            return "Io";
        case FormatErrorCode::NotExr:
            return "NotExr";
        case FormatErrorCode::UnsupportedLayout:
            return "UnsupportedLayout";
        case FormatErrorCode::HeaderParse:
            return "HeaderParse";
        case FormatErrorCode::UnsupportedVersion:
            return "UnsupportedVersion";
        case FormatErrorCode::MissingAttribute:
            return "MissingAttribute";
        case FormatErrorCode::WrongType:
            return "WrongType";
        case FormatErrorCode::UnknownAttribute:
            return "UnknownAttribute";
        case FormatErrorCode::BadValue:
            return "BadValue";
        case FormatErrorCode::SizeLimit:
            return "SizeLimit";
        case FormatErrorCode::SizeMismatch:
            return "SizeMismatch";
        case FormatErrorCode::ChannelMismatch:
            return "ChannelMismatch";
        case FormatErrorCode::CorruptData:
            return "CorruptData";
        case FormatErrorCode::ChecksumMismatch:
            return "ChecksumMismatch";
    }
    return "Unknown";
}

FormatError::FormatError(FormatErrorCode code, const std::string& message, const std::string& file,
                         const std::string& field, const std::string& expected,
                         const std::string& found)
    : Error(to_string(code), message, file, field, expected, found), m_code(code) {}

}  // namespace nearfield
