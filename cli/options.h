#pragma once
// Minimal option parsing for the subcommands: --name value, --flag, positionals.
#include <array>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "nearfield/error.h"

struct Options {
    std::vector<std::string> positional;
    std::map<std::string, std::string> values;
    std::set<std::string> flags;

    Options(const std::vector<std::string>& args, const std::set<std::string>& with_value,
            const std::set<std::string>& flag_names) {
        for (std::size_t i = 0; i < args.size(); ++i) {
            const std::string& a = args[i];
            if (a.rfind("--", 0) == 0 || (a.size() == 2 && a[0] == '-' && a[1] == 'o')) {
                const std::string name = a == "-o" ? "--out-file" : a;
                if (with_value.count(name)) {
                    if (i + 1 >= args.size())
                        throw nearfield::InvalidArgument(name, "a value", "nothing");
                    values[name] = args[++i];
                } else if (flag_names.count(name)) {
                    flags.insert(name);
                } else {
                    throw nearfield::InvalidArgument("option", "one of the documented options",
                                                     "'" + a + "'");
                }
            } else {
                positional.push_back(a);
            }
        }
    }
    std::string get(const std::string& k, const std::string& def = {}) const {
        auto it = values.find(k);
        return it == values.end() ? def : it->second;
    }
    std::string need(const std::string& k) const {
        auto it = values.find(k);
        if (it == values.end())
            throw nearfield::InvalidArgument(k, "a value (required)", "missing");
        return it->second;
    }
    double number(const std::string& k, double def) const {
        auto it = values.find(k);
        if (it == values.end()) return def;
        char* end = nullptr;
        const double v = std::strtod(it->second.c_str(), &end);
        if (!end || *end) throw nearfield::InvalidArgument(k, "a number", "'" + it->second + "'");
        return v;
    }
    std::vector<double> numbers(const std::string& k) const {
        std::vector<double> out;
        std::string s = need(k), cur;
        s += ',';
        for (char c : s) {
            if (c == ',') {
                char* end = nullptr;
                const double v = std::strtod(cur.c_str(), &end);
                if (cur.empty() || !end || *end)
                    throw nearfield::InvalidArgument(k, "comma-separated numbers",
                                                     "'" + need(k) + "'");
                out.push_back(v);
                cur.clear();
            } else {
                cur += c;
            }
        }
        return out;
    }
    bool flag(const std::string& k) const { return flags.count(k) > 0; }
    /// A point or direction given as X,Y,Z.
    std::array<double, 3> triple(const std::string& k) const {
        const auto v = numbers(k);
        if (v.size() != 3)
            throw nearfield::InvalidArgument(k, "X,Y,Z (three comma-separated numbers)",
                                             "'" + get(k) + "'");
        return {v[0], v[1], v[2]};
    }
};
