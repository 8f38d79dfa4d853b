#pragma once
/// \file arguments.h
/// What the subcommands add to CLI11 (libcli11-dev 2.1.2, the argument library): whole
/// numbers in any notation, checked numbers, comma-separated lists, and knobs that stay
/// unset (the library's default) unless given. Ranges are the library's to check, except
/// where a value must fit a C++ type first.
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace nearfield::cli {

/// A number as the tool has always read one (strtod: 0.05, 1e-4, nan and inf too: the
/// library says which it takes), or "expected a number, found 'X'".
CLI::Validator number();

/// A whole number within [lo, hi] in any notation (--rays 1.6e8: CLI11's integers stop at
/// the 'e'), rewritten in digits for CLI11's conversion; else "expected `what`, found 'X'".
CLI::Validator whole_number(double lo, double hi, const std::string& what);

/// A whole number that fits Int.
template <class Int>
CLI::Validator whole_number() {
    return whole_number(double(std::numeric_limits<Int>::lowest()),
                        double(std::numeric_limits<Int>::max()), "a whole number");
}

/// --name VALUE into `target`, shown in the help with the value `target` holds (the library
/// struct's default): numbers checked, whole numbers in any notation.
template <class T>
CLI::Option* add_value(CLI::App& cmd, const std::string& name, T& target, const std::string& help) {
    CLI::Option* o = cmd.add_option(name, target, help)->capture_default_str();
    if constexpr (std::is_floating_point_v<T>) o->check(number());
    if constexpr (std::is_integral_v<T>) o->transform(whole_number<T>());
    return o;
}

/// --name VALUE into `knob`, left unset unless given; `unset` (the help's default) is what
/// the library does then, e.g. "(preset)".
template <class T>
CLI::Option* add_knob(CLI::App& cmd, const std::string& name, std::optional<T>& knob,
                      const std::string& help, const std::string& unset) {
    CLI::Option* o = cmd.add_option_function<T>(
        name, [&knob](const T& v) { knob = v; }, help);
    if constexpr (std::is_floating_point_v<T>) o->check(number());
    if constexpr (std::is_integral_v<T>) o->transform(whole_number<T>());
    return o->default_str(unset);
}

/// --name V1,V2,... (count > 0: exactly that many), each value a number, shown as
/// `type_name` (e.g. "X,Y,Z") with the default `values` holds.
CLI::Option* add_numbers(CLI::App& cmd, const std::string& name, std::vector<double>& values,
                         const std::string& help, const std::string& type_name, int count = 0);

/// The error for a value the command needs and was not given (its own rule, e.g. --out
/// only with a camera): InvalidArgument naming the option.
const std::string& need(const std::string& value, const std::string& option);

}  // namespace nearfield::cli
