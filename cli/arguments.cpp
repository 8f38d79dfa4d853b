#include "arguments.h"

#include <cstdio>

#include "nearfield/error.h"

namespace nearfield::cli {

namespace {

bool parse_number(const std::string& s, double& v) {
    char* end = nullptr;
    v = std::strtod(s.c_str(), &end);
    return !s.empty() && end && *end == '\0';
}

}  // namespace

CLI::Validator number() {
    return CLI::Validator(
        [](std::string& s) -> std::string {
            double v = 0;
            return parse_number(s, v) ? std::string() : "expected a number, found '" + s + "'";
        },
        "", "number");
}

CLI::Validator whole_number(double lo, double hi, const std::string& what) {
    return CLI::Validator(
        [lo, hi, what](std::string& s) -> std::string {
            double v = 0;
            if (!parse_number(s, v) || !(v >= lo && v <= hi) || v != std::floor(v))
                return "expected " + what + ", found '" + s + "'";
            char digits[32];
            std::snprintf(digits, sizeof digits, "%.0f", v);
            s = digits;
            return {};
        },
        "", "whole number");
}

CLI::Option* add_numbers(CLI::App& cmd, const std::string& name, std::vector<double>& values,
                         const std::string& help, const std::string& type_name, int count) {
    // One argument holds the whole list (allow_extra_args(false)): a list never swallows the
    // positional after it.
    CLI::Option* o = cmd.add_option(name, values, help)
                         ->delimiter(',')
                         ->allow_extra_args(false)
                         ->type_name(type_name)
                         ->check(number());
    if (count > 0) o->expected(count);
    std::string shown;
    for (double v : values) shown += (shown.empty() ? "" : ",") + CLI::detail::to_string(v);
    if (!shown.empty()) o->default_str(shown);
    return o;
}

const std::string& need(const std::string& value, const std::string& option) {
    if (value.empty()) throw nearfield::InvalidArgument(option, "a value (required)", "missing");
    return value;
}

}  // namespace nearfield::cli
