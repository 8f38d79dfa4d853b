#pragma once
/// \file utc_time.h
/// The current UTC time as text, for the dates file formats carry.

#include <string>

namespace nearfield {

/// The current UTC time formatted by strftime's `format` (at most 63 characters).
std::string utc_now(const char* format);

}  // namespace nearfield
