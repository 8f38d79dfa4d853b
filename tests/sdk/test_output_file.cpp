// The output rule (output_file.h) on the library's own terms: what output_target follows
// and refuses, how OutputPlan tells one file from another (device and inode for files that
// exist, the normalised path for the rest), and the atomic writer applying it.
#include <sys/stat.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include "nearfield/output_file.h"
#include "nearfield/text_file.h"

using namespace nearfield;

namespace {

std::string fresh_dir(const std::string& name) {
    const std::string d = std::string(NEARFIELD_BINARY_DIR) + "/output-file-" + name;
    std::system(("rm -rf '" + d + "' && mkdir -p '" + d + "'").c_str());
    return d;
}

std::string slurp(const std::string& p) {
    std::ifstream in(p, std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

void put(const std::string& p, const std::string& text) {
    std::ofstream(p, std::ios::binary) << text;
}

}  // namespace

TEST_CASE("output_target follows links and refuses what is not a regular file", "[output]") {
    const std::string d = fresh_dir("target");
    CHECK(output_target(d + "/new.txt") == d + "/new.txt");
    put(d + "/real.txt", "x");
    REQUIRE(::symlink("real.txt", (d + "/link.txt").c_str()) == 0);
    REQUIRE(::symlink("link.txt", (d + "/link2.txt").c_str()) == 0);
    CHECK(output_target(d + "/link2.txt") == d + "/real.txt");
    REQUIRE(::mkfifo((d + "/fifo").c_str(), 0600) == 0);
    REQUIRE(::symlink("fifo", (d + "/to-fifo").c_str()) == 0);
    REQUIRE(::symlink("loop", (d + "/loop").c_str()) == 0);
    for (const char* bad : {"/fifo", "/to-fifo", ""}) {
        try {
            output_target(d + bad);
            FAIL("accepted " << bad);
        } catch (const OutputError& e) {
            CHECK(e.field() == "output");
            CHECK(e.file() == d + bad);
            CHECK(e.expected() == "a regular file or a new file");
            CHECK_THAT(e.found(), Catch::Contains(*bad ? "a FIFO" : "a folder"));
        }
    }
    CHECK_THROWS_WITH(output_target(d + "/loop"), Catch::Contains("too long to follow"));
}

TEST_CASE("OutputPlan tells files apart by inode, and new files by normalised path", "[output]") {
    const std::string d = fresh_dir("plan");
    put(d + "/in.txt", "input");
    REQUIRE(::link((d + "/in.txt").c_str(), (d + "/hard.txt").c_str()) == 0);
    REQUIRE(::mkdir((d + "/sub").c_str(), 0755) == 0);
    REQUIRE(::symlink("sub", (d + "/alias").c_str()) == 0);
    auto refused = [](const OutputPlan& p, const std::string& what) {
        try {
            p.check();
            FAIL("accepted");
        } catch (const OutputError& e) {
            CHECK_THAT(e.what(), Catch::Contains(what));
        }
    };
    // An input under another name (a hard link, a path through "..") is still the input.
    refused(OutputPlan().input(d + "/in.txt").output(d + "/hard.txt", "-o"),
            "-o would replace one of the inputs");
    refused(OutputPlan().input(d + "/in.txt").output(d + "/sub/../in.txt"), "one of the inputs");
    // Two new files are one when their folders resolve alike.
    refused(OutputPlan().output(d + "/sub/a.txt", "--ies").output(d + "/alias/./a.txt", "--ldt"),
            "--ies and --ldt are one file");
    refused(OutputPlan().output(d + "/new/x").output(d + "/new/y/../x"), "are one file");
    // Distinct files pass; empty paths (options not given) are left out.
    CHECK_NOTHROW(OutputPlan()
                      .input(d + "/in.txt")
                      .input("")
                      .output(d + "/sub/a.txt")
                      .output(d + "/sub/b.txt")
                      .output("")
                      .output("")
                      .check());
}

TEST_CASE("the atomic writer writes through a link and never over a FIFO", "[output]") {
    const std::string d = fresh_dir("writer");
    put(d + "/real.txt", "old");
    REQUIRE(::symlink("real.txt", (d + "/link.txt").c_str()) == 0);
    write_text_file(d + "/link.txt", [](std::ostream& o) { o << "new"; });
    struct stat st;
    REQUIRE(::lstat((d + "/link.txt").c_str(), &st) == 0);
    CHECK(S_ISLNK(st.st_mode));
    CHECK(slurp(d + "/real.txt") == "new");
    REQUIRE(::mkfifo((d + "/fifo").c_str(), 0600) == 0);
    CHECK_THROWS_AS(write_text_file(d + "/fifo", [](std::ostream& o) { o << "x"; }), OutputError);
    REQUIRE(::lstat((d + "/fifo").c_str(), &st) == 0);
    CHECK(S_ISFIFO(st.st_mode));
}

TEST_CASE("check_header_text refuses control characters by field", "[output]") {
    CHECK_NOTHROW(check_header_text("luminaire", "Lampe d'été 42"));
    CHECK_THROWS_WITH(
        check_header_text("luminaire", "a\nTILT=INCLUDE"),
        Catch::Contains("field 'luminaire'") && Catch::Contains("character code 10 at position 1"));
    CHECK_THROWS_AS(check_header_text("name", std::string("a\0b", 3)), InvalidArgument);
}
