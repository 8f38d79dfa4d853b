#include "nearfield/interchange/ies.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "nearfield/error.h"
#include "nearfield/far_field.h"
#include "nearfield/text_file.h"
#include "nearfield/utc_time.h"

namespace nearfield {

namespace {

std::vector<double> steps(double step, double last, bool inclusive_last) {
    std::vector<double> v;
    const long n = std::lround(std::floor(last / step + 1e-9));
    for (long i = 0; i <= n; ++i) v.push_back(std::min(last, double(i) * step));
    if (inclusive_last && std::fabs(v.back() - last) > 1e-9) v.push_back(last);
    return v;
}

}  // namespace

IesFile export_ies(const LightField& lf, const std::string& path, const IesExportOptions& opt) {
    if (!(opt.c_step_deg > 0) || !(opt.c_step_deg <= 360) || !(opt.gamma_step_deg > 0) || !(opt.gamma_max_deg > 0) ||
        !(opt.gamma_max_deg <= 180))
        throw InvalidArgument("IES grid", "0 < C step <= 360, gamma step > 0, 0 < gamma max <= 180", "invalid");
    const bool photometric = lf.header().units == Units::Photometric;
    if (!photometric && !(opt.efficacy_lm_per_w > 0))
        throw InvalidArgument("efficacy", "lm/W > 0 for a radiometric light field (IES files hold candela)", "none given");
    const double to_cd = photometric ? 1.0 : opt.efficacy_lm_per_w;
    IesFile f;
    f.vertical_deg = steps(opt.gamma_step_deg, opt.gamma_max_deg, true);
    f.horizontal_deg = steps(opt.c_step_deg, 360.0, true);
    // IES (C, γ) is the direction (sin γ cos C, −sin γ sin C, cos γ) of the luminaire frame:
    // intensity_table's azimuth −C.
    std::vector<double> c_ours(f.horizontal_deg.size());
    for (std::size_t i = 0; i < c_ours.size(); ++i) c_ours[i] = -f.horizontal_deg[i];
    const IntensityTable t = intensity_table(lf, c_ours, f.vertical_deg);
    f.candela.resize(t.values.size());
    // Candela cannot be negative; a signed light field rings below 0 outside its beam.
    const ClampCost clamp = negative_intensity(t);
    f.clamped_values = clamp.values;
    f.clamped_flux_fraction = clamp.flux_fraction;
    for (std::size_t i = 0; i < t.values.size(); ++i) f.candela[i] = std::max(0.0, t.values[i] * to_cd);
    const auto e = lf.support_on_s();  // the luminous area, not the rig's basis extent
    f.length = e[2] - e[0];  // X = +x
    f.width = e[3] - e[1];   // Y = −y
    f.height = 0;
    f.keywords = {{"TEST", opt.test},
                  {"TESTLAB", "nearfield (computed from a measured light field)"},
                  {"ISSUEDATE", utc_now("%d-%b-%Y")},
                  {"MANUFAC", "nearfield"},
                  {"LUMINAIRE", opt.luminaire.empty() ? "near-field light source" : opt.luminaire},
                  {"_NEARFIELD", std::string("far-field intensity of the light field (") +
                                     (lf.planar() ? "exact quadrature over S" : "Gauss-Legendre quadrature over S") +
                                     "); optical axis +z = nadir, +x = C 0, IES Y = -y"},
                  {"_NEARFIELD_FILE_CHECKSUM", lf.header().checksum},
                  {"_NEARFIELD_CLAMPED", std::to_string(clamp.values) + " negative values (basis ringing) written as 0, holding " +
                                             std::to_string(100 * clamp.flux_fraction) + "% of the table's flux"}};
    if (!photometric)
        f.keywords.push_back({"_NEARFIELD_EFFICACY", std::to_string(opt.efficacy_lm_per_w) + " lm/W applied to W/sr"});

    write_text_file(path, [&](std::ostream& o) {
        o << "IESNA:LM-63-2002\r\n";
        for (const auto& [k, v] : f.keywords) o << '[' << k << "] " << v << "\r\n";
        o << "TILT=NONE\r\n";
        char line[256];
        std::snprintf(line, sizeof line, "%d %g %g %zu %zu %d %d %.6g %.6g %.6g\r\n", f.lamps, f.lumens_per_lamp, f.multiplier,
                      f.vertical_deg.size(), f.horizontal_deg.size(), f.photometric_type, f.units_type, f.width, f.length, f.height);
        o << line;
        std::snprintf(line, sizeof line, "%g 1 %g\r\n", f.ballast_factor, f.input_watts);
        o << line;
        // Lines of at most 10 values (LM-63-2002 limits lines to 256 characters).
        auto write_list = [&](const double* v, std::size_t n, const char* fmt) {
            for (std::size_t i = 0; i < n; ++i) {
                std::snprintf(line, sizeof line, fmt, v[i]);
                o << line << ((i + 1) % 10 == 0 || i + 1 == n ? "\r\n" : " ");
            }
        };
        write_list(f.vertical_deg.data(), f.vertical_deg.size(), "%.6g");
        write_list(f.horizontal_deg.data(), f.horizontal_deg.size(), "%.6g");
        for (std::size_t h = 0; h < f.horizontal_deg.size(); ++h)
            write_list(f.candela.data() + h * f.vertical_deg.size(), f.vertical_deg.size(), "%.7g");
    });
    return f;
}

IesFile read_ies(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error("cannot open IES file", path);
    IesFile f;
    std::string line;
    int lineno = 0;
    bool tilt = false;
    auto trim = [](std::string s) {
        while (!s.empty() && (s.back() == '\r' || s.back() == '\n' || s.back() == ' ' || s.back() == '\t')) s.pop_back();
        std::size_t a = 0;
        while (a < s.size() && (s[a] == ' ' || s[a] == '\t')) ++a;
        return s.substr(a);
    };
    while (std::getline(in, line)) {
        ++lineno;
        line = trim(line);
        if (lineno == 1 && line.rfind("IESNA", 0) == 0) continue;  // format line (LM-63-1986 files have none)
        if (line.rfind("TILT=", 0) == 0) {
            if (line != "TILT=NONE")
                throw Error("unsupported tilt data", path, "line " + std::to_string(lineno) + ": TILT", "TILT=NONE", line);
            tilt = true;
            break;
        }
        if (!line.empty() && line[0] == '[') {
            const auto close = line.find(']');
            if (close == std::string::npos)
                throw Error("keyword without closing bracket", path, "line " + std::to_string(lineno), "[KEYWORD] text", line);
            f.keywords.push_back({line.substr(1, close - 1), trim(line.substr(close + 1))});
        }
    }
    if (!tilt) throw Error("no TILT= line: not an IES LM-63 file", path, "TILT", "a line TILT=NONE", "end of file");
    // The rest is numbers separated by blanks, commas or line breaks.
    std::vector<std::pair<double, int>> nums;  // value, line
    while (std::getline(in, line)) {
        ++lineno;
        for (char& c : line)
            if (c == ',') c = ' ';
        std::istringstream ss(line);
        std::string tok;
        while (ss >> tok) {
            char* end = nullptr;
            const double v = std::strtod(tok.c_str(), &end);
            if (end == tok.c_str() || *end != '\0' || !std::isfinite(v))
                throw Error("not a number", path, "line " + std::to_string(lineno), "a finite number", "'" + tok + "'");
            nums.push_back({v, lineno});
        }
    }
    std::size_t at = 0;
    auto next = [&](const char* field) {
        if (at >= nums.size()) throw Error("file ends early", path, field, "more numbers", "end of file");
        return nums[at++];
    };
    auto count = [&](const char* field) {
        const auto [v, ln] = next(field);
        if (!(v >= 1) || v != std::floor(v) || v > 1e6)
            throw Error("bad count", path, "line " + std::to_string(ln) + ": " + field, "an integer >= 1", std::to_string(v));
        return std::size_t(v);
    };
    f.lamps = int(count("number of lamps"));
    f.lumens_per_lamp = next("lumens per lamp").first;
    {
        const auto [m, ml] = next("candela multiplier");
        // A multiplier makes candela of the values; 0, negative or overflowing ones do not.
        if (!(m > 0) || !(m <= 1e12))
            throw Error("bad candela multiplier", path, "line " + std::to_string(ml) + ": candela multiplier", "a value in (0, 1e12]",
                        std::to_string(m));
        f.multiplier = m;
    }
    const std::size_t nv = count("number of vertical angles"), nh = count("number of horizontal angles");
    // The declared table against the numbers the file holds, before anything is allocated
    // for it (a 412 KB file declaring 10^6 x 10^6 angles asked for 3.25 GB): 13 fields of
    // the header's lines remain (8 numbers), then nv + nh angles and nv·nh values (nv, nh
    // ≤ 10^6: the product fits in 64 bits).
    const std::size_t left = nums.size() - at, needed = nv * nh + nv + nh + 8;
    if (needed > left)
        throw Error("file ends early", path, "candela values",
                    std::to_string(nv) + " x " + std::to_string(nh) + " values, their angles and the header (" + std::to_string(needed) +
                        " numbers)",
                    std::to_string(left) + " numbers left");
    const auto [pt, ptl] = next("photometric type");
    if (pt != 1 && pt != 2 && pt != 3)
        throw Error("bad photometric type", path, "line " + std::to_string(ptl) + ": photometric type", "1 (C), 2 (B) or 3 (A)",
                    std::to_string(pt));
    f.photometric_type = int(pt);
    const auto [ut, utl] = next("units type");
    if (ut != 1 && ut != 2)
        throw Error("bad units type", path, "line " + std::to_string(utl) + ": units type", "1 (feet) or 2 (metres)", std::to_string(ut));
    f.units_type = int(ut);
    f.width = next("width").first;
    f.length = next("length").first;
    f.height = next("height").first;
    f.ballast_factor = next("ballast factor").first;
    next("future use");
    f.input_watts = next("input watts").first;
    auto angles = [&](std::size_t n, const char* field) {
        std::vector<double> a;
        for (std::size_t i = 0; i < n; ++i) {
            const auto [v, ln] = next(field);
            if (!a.empty() && !(v > a.back()))
                throw Error("angles not ascending", path, "line " + std::to_string(ln) + ": " + field, "> " + std::to_string(a.back()),
                            std::to_string(v));
            a.push_back(v);
        }
        return a;
    };
    f.vertical_deg = angles(nv, "vertical angles");
    f.horizontal_deg = angles(nh, "horizontal angles");
    f.candela.resize(nv * nh);
    for (std::size_t i = 0; i < nv * nh; ++i) {
        const auto [v, ln] = next("candela values");
        if (v < 0) throw Error("negative candela", path, "line " + std::to_string(ln) + ": candela values", ">= 0", std::to_string(v));
        f.candela[i] = v * f.multiplier;
        if (!std::isfinite(f.candela[i]))
            throw Error("candela value overflows with the multiplier", path, "line " + std::to_string(ln) + ": candela values",
                        "a finite product", std::to_string(v) + " x " + std::to_string(f.multiplier));
    }
    if (at != nums.size())
        throw Error("numbers after the candela values", path, "line " + std::to_string(nums[at].second), "end of file",
                    std::to_string(nums.size() - at) + " more");
    return f;
}

}  // namespace nearfield
