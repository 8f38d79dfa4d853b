#pragma once
/// \file output_file.h
/// The one output rule of nearfield: what any writer of the project (the .nfl writer, wall
/// maps, images, CSV, IES/EULUMDAT/TM-25, JSON records, the rig's manifest and images) may
/// replace, and how a command's outputs are checked against its inputs and each other
/// before it starts any work.
///
/// - An output is a regular file or does not exist yet: a device (/dev/null), FIFO, socket
///   or folder is never replaced.
/// - A symbolic link is followed, as the user named it: the file it points to (through any
///   chain of links) is what is written, and that file must pass the same rule; the link
///   itself stays a link. A link to a device is refused like the device.
/// - An output is none of the command's inputs, and the outputs of one command are distinct
///   files: existing files are compared by device and inode (a hard link or another
///   spelling of the path is the same file), files not yet written by their normalised
///   absolute path (symbolic links of the folders resolved).

#include <string>
#include <vector>

#include "nearfield/error.h"

namespace nearfield {

/// An output that the output rule refuses: names the file, field "output", what was
/// expected and what was found ("a FIFO", "the input MANIFEST.json").
class OutputError : public Error {
  public:
    OutputError(const std::string& message, const std::string& file, const std::string& expected,
                const std::string& found)
        : Error(message, file, "output", expected, found) {}
};

/// The file that writing `path` replaces or creates: `path` itself, or the end of its chain
/// of symbolic links. Throws OutputError when that file exists and is not a regular file, or
/// when the chain is too long or loops.
std::string output_target(const std::string& path);

/// Throws InvalidArgument naming `field` when `text`, which a writer puts into a file's
/// header, holds a control character (C0 or DEL): a newline would start a header line of its
/// own ("TILT=INCLUDE" in a name made our own IES file unreadable).
void check_header_text(const std::string& field, const std::string& text);

/// The outputs of one call, checked as a whole before it starts: each against the rule of
/// output_target, against every input, and against every other output. `what` names the
/// file's role in messages ("--ies", "the wall at 1.2 m"); empty paths (an option not
/// given) are left out.
class OutputPlan {
  public:
    /// A file the call reads.
    OutputPlan& input(const std::string& path, const std::string& what = "input");
    /// A file the call writes.
    OutputPlan& output(const std::string& path, const std::string& what = "output");
    /// Throws OutputError naming the first output that breaks the rule, and the input or
    /// other output it is the same file as.
    void check() const;

  private:
    struct Entry {
        std::string path, what;
    };
    std::vector<Entry> m_inputs, m_outputs;
};

/// A folder that a call writes its outputs into, made with its missing parents when the
/// object is constructed (a folder already there is used as it is). The folders it made are
/// removed again when it is destroyed if they are still empty: a call that fails before it
/// writes anything leaves no empty folder behind, and one that wrote keeps them. Throws
/// OutputError when a part of the path exists and is not a folder, or cannot be made.
class OutputFolder {
  public:
    explicit OutputFolder(const std::string& path);
    ~OutputFolder();
    OutputFolder(const OutputFolder&) = delete;
    OutputFolder& operator=(const OutputFolder&) = delete;

  private:
    void remove_empty();
    std::vector<std::string> m_made;  // outermost first
};

}  // namespace nearfield
