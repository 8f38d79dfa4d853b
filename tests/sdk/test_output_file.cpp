// The output rule (output_file.h) on the library's own terms: what output_target follows
// and refuses, how OutputPlan tells one file from another (device and inode for files that
// exist, the normalised path for the rest), the atomic writer applying it (at the move
// too: move_into_place), and an output folder that leaves nothing behind when a call fails.
#include <sys/stat.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include "nearfield/atomic_file.h"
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

TEST_CASE("the move into place refuses what took the target's place after the check", "[output]") {
    // move_into_place is what runs after output_target's look: a FIFO or a folder standing
    // at the target by then (the check-to-rename race, made here by placing it before the
    // call) is left as it is, and the temporary is removed.
    const std::string d = fresh_dir("move");
    struct stat st;
    put(d + "/tmp1", "new");
    REQUIRE(::mkfifo((d + "/out").c_str(), 0600) == 0);
    CHECK_THROWS_WITH(detail::move_into_place(d + "/tmp1", d + "/out"),
                      Catch::Contains("became a FIFO while it was written"));
    REQUIRE(::lstat((d + "/out").c_str(), &st) == 0);
    CHECK(S_ISFIFO(st.st_mode));
    CHECK(::access((d + "/tmp1").c_str(), F_OK) != 0);
    put(d + "/tmp2", "new");
    REQUIRE(::mkdir((d + "/folder").c_str(), 0755) == 0);
    CHECK_THROWS_AS(detail::move_into_place(d + "/tmp2", d + "/folder"), OutputError);
    REQUIRE(::lstat((d + "/folder").c_str(), &st) == 0);
    CHECK(S_ISDIR(st.st_mode));
    // A regular file is replaced, and a new name created; nothing else is left in the folder.
    put(d + "/old.txt", "old");
    put(d + "/tmp3", "new");
    CHECK(detail::move_into_place(d + "/tmp3", d + "/old.txt").empty());
    CHECK(slurp(d + "/old.txt") == "new");
    put(d + "/tmp4", "fresh");
    CHECK(detail::move_into_place(d + "/tmp4", d + "/fresh.txt").empty());
    CHECK(slurp(d + "/fresh.txt") == "fresh");
    CHECK(::access((d + "/tmp3").c_str(), F_OK) != 0);
    CHECK(::access((d + "/tmp4").c_str(), F_OK) != 0);
}

TEST_CASE("an output folder made for a call that fails is removed again", "[output]") {
    const std::string d = fresh_dir("folder");
    struct stat st;
    {
        const OutputFolder f(d + "/a/b/c");
        REQUIRE(::stat((d + "/a/b/c").c_str(), &st) == 0);
        CHECK(S_ISDIR(st.st_mode));
    }  // nothing written: all three made folders go
    CHECK(::access((d + "/a").c_str(), F_OK) != 0);
    {
        const OutputFolder f(d + "/a/b");
        put(d + "/a/b/x.txt", "x");
    }  // written into: kept
    CHECK(slurp(d + "/a/b/x.txt") == "x");
    {
        const OutputFolder f(d + "/a/b/empty");  // an existing parent is never removed
    }
    CHECK(::access((d + "/a/b/empty").c_str(), F_OK) != 0);
    CHECK(::access((d + "/a/b").c_str(), F_OK) == 0);
    put(d + "/file", "x");
    CHECK_THROWS_WITH(
        OutputFolder(d + "/file/sub"),
        Catch::Contains("'" + d + "/file' is not a folder") && Catch::Contains("a regular file"));
    CHECK(slurp(d + "/file") == "x");
}
