#pragma once
/// \file text_file.h
/// Writing a text file so that a failure never leaves a half-written file in place of a
/// good one: the body goes to PATH.tmp, which is renamed over PATH only when complete.

#include <functional>
#include <ostream>
#include <string>

namespace nearfield {

/// Call body(stream) on PATH.tmp, then rename it to PATH. Throws Error naming the file if
/// it cannot be created, written or renamed (the temporary is removed then). Exceptions
/// from `body` propagate after the temporary is removed.
void write_text_file(const std::string& path, const std::function<void(std::ostream&)>& body);

}  // namespace nearfield
