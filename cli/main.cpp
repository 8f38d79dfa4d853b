// nearfield: the one command-line tool. Each subcommand parses its options and calls the
// library; errors thrown by the library become one line on stderr and exit code 1.
#include <cstdio>
#include <cstring>
#include <iostream>
#include <string>
#include <vector>

#include "nearfield/error.h"

namespace {

int usage(std::FILE* to) {
    std::fprintf(to,
                 "usage: nearfield <command> [options]\n"
                 "commands:\n"
                 "  version                      print the version\n");
    return to == stdout ? 0 : 2;
}

}  // namespace

int main(int argc, char** argv) {
    if (argc < 2) return usage(stderr);
    const std::string cmd = argv[1];
    std::vector<std::string> args(argv + 2, argv + argc);
    try {
        if (cmd == "--help" || cmd == "-h" || cmd == "help") return usage(stdout);
        if (cmd == "version" || cmd == "--version") {
            std::printf("nearfield %s\n", NEARFIELD_VERSION);
            return 0;
        }
        std::fprintf(stderr, "nearfield: unknown command '%s'\n", cmd.c_str());
        return usage(stderr);
    } catch (const nearfield::Error& e) {
        std::fprintf(stderr, "nearfield %s: %s\n", cmd.c_str(), e.what());
        return 1;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "nearfield %s: %s\n", cmd.c_str(), e.what());
        return 1;
    }
}
