#pragma once
// The command-line tool's progress bar: the library's progress reports drawn on stderr.
#include "nearfield/progress.h"

namespace nearfield::cli {

/// One line on stderr, redrawn in place: the call, a 30-character bar, percent, done/total,
/// rate and time left; the final report ends the line with the time taken. A
/// ProgressHandler (the tool calls it from one thread at a time per call).
void draw_progress_bar(const ProgressReport& r);

/// Installs draw_progress_bar when stderr is a terminal, or as NEARFIELD_PROGRESS says
/// (0: never, anything else: always).
void install_progress_bar();

}  // namespace nearfield::cli
