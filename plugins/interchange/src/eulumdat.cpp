#include "nearfield/interchange/eulumdat.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>

#include "nearfield/error.h"
#include "nearfield/far_field.h"
#include "nearfield/input_file.h"
#include "nearfield/output_file.h"
#include "nearfield/text_file.h"
#include "nearfield/utc_time.h"

namespace nearfield {

EulumdatFile export_eulumdat(const LightField& lf, const std::string& path,
                             const EulumdatExportOptions& opt) {
    OutputPlan().output(path, "the EULUMDAT file").check();  // before any work
    auto divides = [](double step, double whole) {
        return step == 0 ||
               (step > 0 && std::fabs(whole / step - std::round(whole / step)) <= 1e-9);
    };
    if (!divides(opt.c_step_deg, 360) || !divides(opt.gamma_step_deg, 180))
        throw InvalidArgument(
            "EULUMDAT grid", "steps dividing 360° (C) and 180° (γ), or 0 to have them chosen",
            message_number(opt.c_step_deg) + ", " + message_number(opt.gamma_step_deg));
    check_header_text("luminaire", opt.luminaire);
    check_header_text("path", path);  // its file name is line 5 of the file
    const double to_lm = lumens_per_unit(lf, opt.efficacy_lm_per_w, "EULUMDAT holds cd/klm");
    EulumdatFile f;
    f.lamp_flux_lm = lf.flux() * to_lm;
    if (!(f.lamp_flux_lm > 0))
        throw InvalidArgument("light field", "a positive flux", message_number(f.lamp_flux_lm));
    FarFieldGridRequest q;
    q.c_step_deg = opt.c_step_deg, q.gamma_step_deg = opt.gamma_step_deg, q.gamma_max_deg = 180;
    q.close_circle = false;
    q.flux_tolerance = opt.flux_tolerance;
    q.format = "EULUMDAT";
    const FarFieldGrid grid = far_field_grid(lf, q);
    const IntensityTable& t = grid.table;
    f.c_deg = t.c_deg;
    f.gamma_deg = t.gamma_deg;
    f.flux_ratio = grid.flux_ratio;
    f.flux_ratios = grid.flux_ratios;
    f.uncovered_values = grid.uncovered;
    f.covered_gamma_max_deg = grid.covered_gamma_max_deg;
    f.cd_per_klm.resize(t.values.size());
    const ClampCost clamp = negative_intensity(t);  // EULUMDAT holds no negative intensity either
    f.clamped_values = clamp.values;
    f.clamped_flux_fraction = clamp.flux_fraction;
    for (std::size_t i = 0; i < t.values.size(); ++i)
        f.cd_per_klm[i] = std::max(0.0, t.values[i] * to_lm) * 1000.0 / f.lamp_flux_lm;
    // The luminous area: where the light field's light crosses S (99.9% of Σ|L|), not the
    // rig's basis extent. EULUMDAT's fields hold whole millimetres, 4 digits.
    const auto e = lf.support_on_s();
    f.length_mm = f.lum_length_mm = std::min(9999.0, std::round(1000 * (e[2] - e[0])));
    f.width_mm = f.lum_width_mm = std::min(9999.0, std::round(1000 * (e[3] - e[1])));
    if (!(opt.height_mm >= 0) || !(opt.height_mm <= 9999))
        throw InvalidArgument("height_mm",
                              "a luminaire height of 0 to 9999 mm (EULUMDAT's 4 digits)",
                              message_number(opt.height_mm));
    f.height_mm = std::round(opt.height_mm);
    f.company = "nearfield (computed from a measured light field)";
    f.report = "far-field intensity of " + lf.header().checksum;
    f.luminaire = opt.luminaire;
    f.luminaire_number = "-";
    const auto slash = path.find_last_of('/');
    f.file_name = path.substr(slash == std::string::npos ? 0 : slash + 1);
    f.date = utc_now("%Y-%m-%d");
    write_text_file(path, [&](std::ostream& o) {
        auto line = [&](const std::string& s) { o << s.substr(0, 78) << "\r\n"; };
        auto num = [&](double v) {
            char b[32];
            std::snprintf(b, sizeof b, "%.6g", v);
            o << b << "\r\n";
        };
        line(f.company);
        num(f.type);
        num(f.symmetry);
        num(double(f.c_deg.size()));
        num(grid.c_step_deg);
        num(double(f.gamma_deg.size()));
        num(grid.gamma_step_deg);
        line(f.report);
        line(f.luminaire);
        line(f.luminaire_number);
        line(f.file_name);
        line(f.date);
        num(f.length_mm), num(f.width_mm), num(f.height_mm);
        num(f.lum_length_mm), num(f.lum_width_mm);
        for (int i = 0; i < 4; ++i) num(0);  // heights of the luminous area at C0, C90, C180, C270
        num(f.downward_flux_percent), num(f.lor_percent), num(f.conversion_factor), num(f.tilt_deg);
        num(1);                          // one set of lamps
        num(1);                          // number of lamps
        line("near-field light field");  // lamp type: EULUMDAT allows 24 characters
        num(f.lamp_flux_lm);
        line("-");                            // colour temperature
        line("-");                            // colour rendering
        num(0);                               // wattage
        for (int i = 0; i < 10; ++i) num(0);  // direct ratios (not modelled)
        for (double c : f.c_deg) num(c);
        for (double g : f.gamma_deg) num(g);
        for (double v : f.cd_per_klm) num(v);
    });
    return f;
}

double EulumdatFile::value(double c_deg_in, double gamma) const {
    if (gamma_deg.empty() || c_deg.empty() || !std::isfinite(c_deg_in) || !std::isfinite(gamma))
        return 0.0;
    // Fold C into the stored range (Isym: 1 any plane; 2 mirror about C0–C180; 3 about
    // C90–C270; 4 both), then interpolate linearly in C and γ.
    double c = std::fmod(c_deg_in, 360.0);
    if (c < 0) c += 360.0;
    if (symmetry == 1) c = c_deg.front();
    if (symmetry == 2 || symmetry == 4) c = c <= 180.0 ? c : 360.0 - c;
    if (symmetry == 4) c = c <= 90.0 ? c : 180.0 - c;
    if (symmetry == 3) c = (c >= 90.0 && c <= 270.0) ? c : std::fmod(540.0 - c, 360.0);
    auto bracket = [](const std::vector<double>& a, double x, std::size_t& i, double& t,
                      bool periodic) {
        if (a.size() == 1) {
            i = 0;
            t = 0;
            return true;
        }
        if (!periodic && (x < a.front() || x > a.back())) return false;
        std::size_t k = std::size_t(std::upper_bound(a.begin(), a.end(), x) - a.begin());
        if (k == 0) k = 1;
        if (k >= a.size()) {
            if (!periodic || x <= a.back())
                k = a.size() - 1;
            else {  // between the last plane and 360 = the first
                i = a.size() - 1;
                t = (x - a.back()) / (a.front() + 360.0 - a.back());
                return true;
            }
        }
        i = k - 1;
        t = (x - a[i]) / (a[k] - a[i]);
        return true;
    };
    std::size_t ic = 0, ig = 0;
    double tc = 0, tg = 0;
    if (!bracket(gamma_deg, gamma, ig, tg, false)) return 0.0;
    if (!bracket(c_deg, c, ic, tc, symmetry == 0)) return 0.0;
    const std::size_t ic1 = ic + 1 < c_deg.size() ? ic + 1 : 0,
                      ig1 = std::min(ig + 1, gamma_deg.size() - 1);
    const double a = at(ic, ig) * (1 - tg) + at(ic, ig1) * tg;
    const double b = c_deg.size() > 1 ? at(ic1, ig) * (1 - tg) + at(ic1, ig1) * tg : a;
    return a * (1 - tc) + b * tc;
}

EulumdatFile read_eulumdat(const std::string& path) {
    // EULUMDAT has at most 3600 x 1801 intensities of a line each: 64 MB holds any real
    // file. Its lines are read in place, one at a time, from the file's text.
    constexpr std::uint64_t kMaxBytes = 64u << 20;
    const std::string buf = read_input_file(path, "EULUMDAT file", kMaxBytes);
    std::size_t pos = 0, at = 0;  // the next byte; lines read so far
    auto text = [&](const char* field) {
        if (pos >= buf.size())
            throw Error("file ends early", path, "line " + std::to_string(at + 1) + ": " + field,
                        "a line", "end of file");
        const std::size_t eol = std::min(buf.find('\n', pos), buf.size());
        std::string s = buf.substr(pos, std::min<std::size_t>(eol - pos, 4096));
        pos = std::min(eol + 1, buf.size());
        ++at;
        while (!s.empty() && (s.back() == '\r' || s.back() == ' ')) s.pop_back();
        return s;
    };
    // Lines left, at most: every line takes at least its line break (the last may have none).
    auto lines_left = [&] {
        return std::size_t(std::count(buf.begin() + std::ptrdiff_t(pos), buf.end(), '\n')) + 1;
    };
    auto number = [&](const char* field) {
        const std::string s = text(field);
        // EULUMDAT files from some tools use a decimal comma.
        std::string t = s;
        for (char& c : t)
            if (c == ',') c = '.';
        char* end = nullptr;
        const double v = std::strtod(t.c_str(), &end);
        while (end && *end == ' ') ++end;
        if (t.empty() || !end || *end != '\0' || !std::isfinite(v))
            throw Error("not a number", path, "line " + std::to_string(at) + ": " + field,
                        "a number", "'" + s + "'");
        return v;
    };
    auto count = [&](const char* field, double lo, double hi) {
        const double v = number(field);
        if (v != std::floor(v) || v < lo || v > hi)
            throw Error("bad value", path, "line " + std::to_string(at) + ": " + field,
                        "an integer " + std::to_string(int(lo)) + "…" + std::to_string(int(hi)),
                        message_number(v));
        return int(v);
    };
    EulumdatFile f;
    f.company = text("company");
    f.type = count("Ityp", 0, 3);
    f.symmetry = count("Isym", 0, 4);
    const int mc = count("Mc", 1, 3600);
    // Isym 2 and 3 store half the planes, 4 a quarter: Mc must divide.
    if ((f.symmetry == 2 || f.symmetry == 3) && mc % 2 != 0)
        throw Error("bad value", path, "line 4: Mc",
                    "an even number of C-planes for symmetry " + std::to_string(f.symmetry),
                    std::to_string(mc));
    if (f.symmetry == 4 && mc % 4 != 0)
        throw Error("bad value", path, "line 4: Mc", "a multiple of 4 C-planes for symmetry 4",
                    std::to_string(mc));
    number("Dc");
    const int ng = count("Ng", 1, 1801);
    number("Dg");
    f.report = text("measurement report");
    f.luminaire = text("luminaire name");
    f.luminaire_number = text("luminaire number");
    f.file_name = text("file name");
    f.date = text("date/user");
    f.length_mm = number("length"), f.width_mm = number("width"), f.height_mm = number("height");
    f.lum_length_mm = number("luminous length"), f.lum_width_mm = number("luminous width");
    for (int i = 0; i < 4; ++i) number("luminous area height");
    f.downward_flux_percent = number("DFF"), f.lor_percent = number("LORL"),
    f.conversion_factor = number("conversion factor");
    f.tilt_deg = number("tilt");
    const int sets = count("number of lamp sets", 1, 20);
    for (int s = 0; s < sets; ++s) {
        count("number of lamps", -1000, 1000);  // negative: absolute photometry in some files
        text("type of lamps");
        const double flux = number("total luminous flux of lamps");
        if (s == 0) f.lamp_flux_lm = flux;
        text("colour temperature");
        text("colour rendering");
        number("wattage");
    }
    for (int i = 0; i < 10; ++i) number("direct ratio");
    for (int i = 0; i < mc; ++i) f.c_deg.push_back(number("C angle"));
    for (int i = 0; i < ng; ++i) f.gamma_deg.push_back(number("gamma angle"));
    // The stored planes (EULUMDAT: all Mc angles listed, intensities for a range of them):
    // Isym 1 one plane; 2 C0…C180; 3 C90…C270; 4 C0…C90; 0 all.
    int first = 0, stored = mc;
    if (f.symmetry == 1) stored = 1;
    if (f.symmetry == 2 || f.symmetry == 3) stored = mc / 2 + 1;
    if (f.symmetry == 4) stored = mc / 4 + 1;
    if (f.symmetry == 3) {
        while (first < mc && f.c_deg[std::size_t(first)] < 90.0 - 1e-9) ++first;
        if (first + stored > mc)
            throw Error("bad value", path, "C angles",
                        "C-planes from 90 to 270 degrees for symmetry 3", "too few angles from 90");
    }
    f.c_deg = std::vector<double>(f.c_deg.begin() + first, f.c_deg.begin() + first + stored);
    const std::size_t values = std::size_t(stored) * std::size_t(ng);
    if (values > lines_left())
        throw Error("file ends early", path, "luminous intensity",
                    std::to_string(stored) + " x " + std::to_string(ng) + " values, one per line",
                    std::to_string(lines_left()) + " lines left");
    f.cd_per_klm.reserve(values);
    for (std::size_t i = 0; i < values; ++i) {
        const double v = number("luminous intensity");
        if (v < 0)
            throw Error("negative intensity", path,
                        "line " + std::to_string(at) + ": luminous intensity", ">= 0",
                        message_number(v));
        f.cd_per_klm.push_back(v * f.conversion_factor);
    }
    return f;
}

}  // namespace nearfield
