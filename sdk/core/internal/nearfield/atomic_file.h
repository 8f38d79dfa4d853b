#pragma once
// Internal: the one atomic writer of the project. Every output file (.nfl, images, text)
// lands whole or not at all: it is written under a temporary name unique to the process and
// the call (two concurrent writers of one path once shared a fixed ".tmp" name and both
// reported success for data that was not what landed), in the same folder so the rename is
// atomic; fsync before the rename, the folder after it.
//
// Both steps apply the output rule of output_file.h: a device, FIFO, socket or folder at
// the path is never replaced (OutputError, before the temporary exists, and again at the
// move, which looks at what it replaces in the same step: move_into_place), and a symbolic
// link is followed: the temporary is made beside the link's target and renamed over it, so
// the link stays and its target gets the bytes.
#include <string>

namespace nearfield::detail {

/// What a stat mode is, for messages: "a regular file", "a FIFO", "a character device"...
std::string file_kind(unsigned mode);

/// Moves the temporary `tmp` to `target` (a path output_target has resolved) without the
/// check-to-rename race: a target that does not exist is created only if it still does not
/// (renameat2 RENAME_NOREPLACE), an existing regular file is swapped with the temporary in
/// one step (RENAME_EXCHANGE) and what came out is looked at before it is removed, so a
/// device, FIFO or folder that took the target's place after the check is swapped back
/// unchanged (OutputError, `tmp` removed). Filesystems without the flags get the plain
/// rename. Returns an empty string on success, else why it failed (`tmp` left for the
/// caller to remove).
std::string move_into_place(const std::string& tmp, const std::string& target);

/// output_target(`path`) + ".tmp-<pid>-<n>" + the extension of `path` (image writers choose
/// the format by it). Throws OutputError when `path` breaks the output rule.
std::string unique_temp_name(const std::string& path);

/// fsync `tmp` (when `durable`), rename it over output_target(`path`), fsync the folder
/// (when `durable`). Returns an empty string on success; otherwise `tmp` has been removed
/// and the result says why, for the caller's own error type. Throws OutputError (after
/// removing `tmp`) when `path` has come to break the output rule since the temporary was
/// named.
std::string try_commit_file(const std::string& tmp, const std::string& path, bool durable = true);

/// try_commit_file, throwing Error naming `path` on failure.
void commit_file(const std::string& tmp, const std::string& path, bool durable = true);

}  // namespace nearfield::detail
