#pragma once
// The named corrupt corpora of the readers of outside data (tests/data/corrupt/<reader>/,
// written by make_reader_corpus.py): every file must be refused with a nearfield::Error
// whose message names the file and contains the parts listed for it in expected.tsv
// ("file<TAB>part<TAB>part..."), and every file of the folder must be listed there.
#include <dirent.h>

#include <catch2/catch.hpp>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "nearfield/error.h"

namespace nearfield_test {

inline std::string corpus_dir(const std::string& reader) {
    return std::string(NEARFIELD_SOURCE_DIR) + "/tests/data/corrupt/" + reader;
}

template <class Read>
void check_reader_corpus(const std::string& reader, Read read) {
    const std::string dir = corpus_dir(reader);
    std::ifstream tsv(dir + "/expected.tsv");
    REQUIRE(tsv);
    std::set<std::string> listed;
    for (std::string line; std::getline(tsv, line);) {
        if (line.empty() || line[0] == '#') continue;
        std::vector<std::string> parts;
        std::stringstream ss(line);
        for (std::string p; std::getline(ss, p, '\t');) parts.push_back(p);
        REQUIRE(parts.size() >= 2);
        const std::string path = dir + "/" + parts[0];
        listed.insert(parts[0]);
        INFO(reader << " corpus: " << parts[0]);
        std::string message;
        try {
            read(path);
            FAIL("accepted: " << parts[0]);
        } catch (const nearfield::Error& e) {
            message = e.what();
        } catch (const std::exception& e) {
            // Not the project's error: a crash for a caller that catches nearfield::Error.
            FAIL_CHECK("not a nearfield::Error: " << e.what());
            continue;
        }
        INFO("message: " << message);
        CHECK(message.find(parts[0]) != std::string::npos);  // names the file
        for (std::size_t i = 1; i < parts.size(); ++i)
            CHECK(message.find(parts[i]) != std::string::npos);
    }
    // Every file of the folder is a case (a new file cannot be left out by accident).
    DIR* d = opendir(dir.c_str());
    REQUIRE(d);
    std::size_t files = 0;
    while (const dirent* e = readdir(d)) {
        const std::string name = e->d_name;
        if (name == "." || name == ".." || name == "expected.tsv") continue;
        ++files;
        INFO("file not in expected.tsv: " << name);
        CHECK(listed.count(name) == 1);
    }
    closedir(d);
    CHECK(files == listed.size());
}

}  // namespace nearfield_test
