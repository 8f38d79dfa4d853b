// What an Error carries is printable text (error.h): bytes quoted from a binary file or a
// file name that is not UTF-8 come out as \xNN, so a terminal shows them and Python can
// decode the message (read_ies on a binary file raised UnicodeDecodeError). And a path
// with a NUL byte is refused by name instead of naming another file (input_file.h).
#include <catch2/catch.hpp>
#include <string>

#include "nearfield/error.h"
#include "nearfield/input_file.h"
#include "nearfield/output_file.h"

using namespace nearfield;

TEST_CASE("error: the parts of every Error are printable UTF-8", "[error][hostile]") {
    CHECK(printable_text("plain text, 1.5 m") == "plain text, 1.5 m");
    CHECK(printable_text("Zürich → 3 µm") == "Zürich → 3 µm");  // valid UTF-8 kept
    CHECK(printable_text(std::string("a\0b\n\x7f", 5)) == "a\\x00b\\x0a\\x7f");
    CHECK(printable_text("\xff\xfe") == "\\xff\\xfe");                    // not UTF-8
    CHECK(printable_text("\xc3") == "\\xc3");                             // a sequence cut short
    CHECK(printable_text("\xc0\xaf") == "\\xc0\\xaf");                    // overlong
    CHECK(printable_text("\xed\xa0\x80") == "\\xed\\xa0\\x80");           // a surrogate
    CHECK(printable_text("\xf4\x90\x80\x80") == "\\xf4\\x90\\x80\\x80");  // beyond U+10FFFF
    const Error e("bad line", "lamp\xff.ies", "line 3", "a number", "\x01\x02TILT");
    CHECK(std::string(e.what()) ==
          "file 'lamp\\xff.ies': field 'line 3': bad line: expected a number, found "
          "\\x01\\x02TILT");
    CHECK(e.file() == "lamp\\xff.ies");
    CHECK(e.found() == "\\x01\\x02TILT");
}

TEST_CASE("error: a path with a NUL byte is refused by name, never truncated",
          "[error][output][hostile]") {
    const std::string path("out.ies\0/etc/passwd", 19);
    CHECK_THROWS_WITH(input_file_size(path, "IES file", 1000),
                      "field 'IES file': invalid argument: expected a path without NUL bytes, "
                      "found 'out.ies\\x00/etc/passwd' (a NUL byte at position 7)");
    CHECK_THROWS_WITH(
        OutputPlan().output(path, "--ies").check(),
        Catch::Contains("field '--ies'") && Catch::Contains("NUL byte at position 7"));
    CHECK_THROWS_WITH(OutputPlan().input(path, "FILE.nfl").output("x.ies").check(),
                      Catch::Contains("field 'FILE.nfl'"));
    CHECK_THROWS_WITH(output_target(path), Catch::Contains("field 'the output'"));
}

TEST_CASE("error: an empty path is refused by name, not as a file not found",
          "[error][output][hostile]") {
    // "cannot open: No such file or directory" named no file (the Python sweep, issue 33).
    CHECK_THROWS_WITH(input_file_size("", "IES file", 1000),
                      "field 'IES file': invalid argument: expected a path, found an empty one");
    // An OutputPlan leaves an empty path out (an option not given); the writer's own
    // output_target refuses it.
    CHECK_THROWS_WITH(output_target(""),
                      "field 'the output': invalid argument: expected a path, found an empty one");
}
