// The report's headline number: converting a filtered acquisition. Simulates the `paper`
// preset (23×15 images of 960×840 floats) once, then in one run and on the same cores:
// reading every image with OpenImageIO alone (the floor), the exact conversion, and the
// K-tap conversions, each with its peak memory (measured in a child process) and the disk
// wall error at 1.2 m and 3.0 m inside ±14° against the closed form.
// Usage: bench_convert [--preset paper|small] [--rays N] [--dir D] [--repeat R] [--only A,B]
//        [--reuse]
// --only runs the named conversion rows alone ("dual exact,nonneg rl (default)"); --reuse
// converts the acquisition already in D (its manifest.json) instead of simulating one.
#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenImageIO/imageio.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "nearfield/converter.h"
#include "nearfield/light_field.h"
#include "nearfield/manifest.h"
#include "nearfield/simulator/luminaire.h"
#include "nearfield/simulator/planar_rig.h"
#include "nearfield/wall_map.h"

using namespace nearfield;
using clk = std::chrono::steady_clock;

namespace {

double read_all(const Manifest& m, int threads) {
    const auto t0 = clk::now();
    std::atomic<std::size_t> next{0};
    auto work = [&] {
        std::vector<float> px;
        for (std::size_t i; (i = next++) < m.images.size();) {
            auto in = OIIO::ImageInput::open(m.directory + "/" + m.images[i].file);
            if (!in) continue;
            px.resize(std::size_t(in->spec().width) * std::size_t(in->spec().height) *
                      std::size_t(in->spec().nchannels));
            in->read_image(0, 0, 0, in->spec().nchannels, OIIO::TypeDesc::FLOAT, px.data());
        }
    };
    std::vector<std::thread> pool;
    for (int t = 1; t < threads; ++t) pool.emplace_back(work);
    work();
    for (auto& t : pool) t.join();
    return std::chrono::duration<double>(clk::now() - t0).count();
}

// The same reads through OpenEXR's own API (one FLOAT slice per channel, no OIIO layer):
// issue 12 found OIIO's read about 0.7x of the read time slower than OpenEXR's.
double read_all_openexr(const Manifest& m, int threads) {
    const auto t0 = clk::now();
    std::atomic<std::size_t> next{0};
    auto work = [&] {
        std::vector<float> px;
        for (std::size_t i; (i = next++) < m.images.size();) {
            Imf::InputFile in((m.directory + "/" + m.images[i].file).c_str(), 1);
            const Imath::Box2i dw = in.header().dataWindow();
            const std::size_t w = std::size_t(dw.max.x - dw.min.x + 1),
                              h = std::size_t(dw.max.y - dw.min.y + 1);
            std::size_t nc = 0;
            for (auto it = in.header().channels().begin(); it != in.header().channels().end(); ++it)
                ++nc;
            px.resize(w * h * nc);
            Imf::FrameBuffer fb;
            std::size_t c = 0;
            for (auto it = in.header().channels().begin(); it != in.header().channels().end();
                 ++it, ++c)
                fb.insert(it.name(), Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(px.data() + c),
                                                sizeof(float) * nc, sizeof(float) * nc * w));
            in.setFrameBuffer(fb);
            in.readPixels(dw.min.y, dw.max.y);
        }
    };
    std::vector<std::thread> pool;
    for (int t = 1; t < threads; ++t) pool.emplace_back(work);
    work();
    for (auto& t : pool) t.join();
    return std::chrono::duration<double>(clk::now() - t0).count();
}

// Run the CLI (`nearfield convert`, the tool users run) in a child process: its wall time
// and peak RSS (MB). fork+exec, since forking a process that holds thread pools is unsafe.
std::pair<double, double> run_convert(const std::string& cli, const std::string& manifest,
                                      const std::string& out,
                                      const std::vector<std::string>& options, int threads) {
    std::vector<std::string> args = {
        cli, "convert", manifest, "-o", out, "--threads", std::to_string(threads)};
    args.insert(args.end(), options.begin(), options.end());
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    const auto t0 = clk::now();
    const pid_t pid = fork();
    if (pid == 0) {
        if (!freopen("/dev/null", "w", stdout) || !freopen("/dev/null", "w", stderr)) _exit(127);
        execv(cli.c_str(), argv.data());
        _exit(127);
    }
    int status = 0;
    rusage ru{};
    wait4(pid, &status, 0, &ru);
    const double t = std::chrono::duration<double>(clk::now() - t0).count();
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
        std::fprintf(stderr, "bench_convert: '%s convert' failed\n", cli.c_str());
        std::exit(1);
    }
    return {t, double(ru.ru_maxrss) / 1024.0};
}

double wall_error(const std::string& nfl, double d) {
    const LightField lf = LightField::load(nfl);
    WallMap w = make_wall(d, 30.0, 121);
    WallMap ref = w;
    const auto xs = w.xs(), ys = w.ys();
    w.values = lf.wall_irradiance(d, xs, ys);
    for (int y = 0; y < w.ny; ++y)
        for (int x = 0; x < w.nx; ++x)
            ref.values[std::size_t(y) * std::size_t(w.nx) + std::size_t(x)] =
                disk_irradiance_closed_form(0.05, 1.0, d,
                                            std::hypot(xs[std::size_t(x)], ys[std::size_t(y)]));
    return compare_walls(w, ref, 14.0).rms_rel_peak;
}

}  // namespace

int main(int argc, char** argv) {
    std::string preset = "paper", dir = "/tmp/nearfield-bench-convert";
    std::uint64_t rays = 0;
    int repeat = 2;
    std::string only;  // ",name,name," or empty: every row
    bool reuse = false;
    for (int i = 1; i < argc; ++i) {
        if (!std::strcmp(argv[i], "--preset") && i + 1 < argc)
            preset = argv[++i];
        else if (!std::strcmp(argv[i], "--rays") && i + 1 < argc)
            rays = std::strtoull(argv[++i], nullptr, 10);
        else if (!std::strcmp(argv[i], "--dir") && i + 1 < argc)
            dir = argv[++i];
        else if (!std::strcmp(argv[i], "--repeat") && i + 1 < argc)
            repeat = std::atoi(argv[++i]);
        else if (!std::strcmp(argv[i], "--only") && i + 1 < argc)
            only = std::string(",") + argv[++i] + ",";
        else if (!std::strcmp(argv[i], "--reuse"))
            reuse = true;
        else {
            std::fprintf(stderr,
                         "usage: bench_convert [--preset paper|small] [--rays N] [--dir D] "
                         "[--repeat R] [--only A,B] [--reuse]\n");
            return 2;
        }
    }
    const int threads = int(std::max(1u, std::thread::hardware_concurrency()));
    std::string cli = argv[0];
    cli = cli.substr(0, cli.find_last_of('/') + 1) + "nearfield";
    const auto disk = make_disk(0.05, 1.0);
    PlanarRigSettings s = planar_preset(preset, *disk);
    if (rays) s.rays = rays;
    // Simulated in a child too (the CLI), so this process starts no thread pool before forking.
    const auto t0 = clk::now();
    if (!(reuse && access((dir + "/manifest.json").c_str(), R_OK) == 0)) {
        const pid_t pid = fork();
        if (pid == 0) {
            if (!freopen("/dev/null", "w", stdout)) _exit(127);
            const std::string r = std::to_string(s.rays);
            execl(cli.c_str(), cli.c_str(), "simulate", "--luminaire", "disk", "--rig", "planar",
                  "--preset", preset.c_str(), "--rays", r.c_str(), "--out", dir.c_str(),
                  (char*)nullptr);
            _exit(127);
        }
        int status = 0;
        waitpid(pid, &status, 0);
        if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
            std::fprintf(stderr, "bench_convert: simulation failed\n");
            return 1;
        }
    }
    const double t_sim = std::chrono::duration<double>(clk::now() - t0).count();
    SimulationReport sim;
    sim.rays = s.rays;
    sim.grid = s.grid;
    const Manifest man = read_manifest(dir + "/manifest.json");
    std::printf(
        "# conversion of the '%s' preset: %d x %d images of %d x %d floats (disk, %.2g rays "
        "simulated in %.1f s, %.1f M rays/s), %d threads\n",
        preset.c_str(), sim.grid[0], sim.grid[1], s.pixels[0], s.pixels[1], double(sim.rays), t_sim,
        double(sim.rays) / t_sim / 1e6, threads);
    double t_read = 1e30;
    // The OpenImageIO floor runs in this process; afterwards it only forks to exec.
    double t_exr = 1e30;
    for (int r = 0; r < repeat; ++r) {
        t_read = std::min(t_read, read_all(man, threads));
        t_exr = std::min(t_exr, read_all_openexr(man, threads));
    }
    std::printf("%-26s %10s %10s %10s %14s %14s  %s\n", "step", "seconds", "x read", "peak MB",
                "wall err 1.2m", "wall err 3.0m", "solver");
    std::printf("%-26s %10.3f %10.2f %10s %14s %14s\n", "read images (OIIO only)", t_read, 1.0, "-",
                "-", "-");
    std::printf("%-26s %10.3f %10.2f %10s %14s %14s\n", "read images (OpenEXR only)", t_exr,
                t_exr / t_read, "-", "-", "-");
    std::fflush(stdout);
    // The duals, then the non-negative projections (docs/NONNEGATIVE.md): Richardson-Lucy
    // with its default refinement and iterations, its knobs, and least squares.
    const std::vector<std::pair<std::string, std::vector<std::string>>> runs = {
        {"dual exact", {"--dual", "exact"}},
        {"dual taps=5", {"--dual", "taps=5"}},
        {"dual taps=9", {"--dual", "taps=9"}},
        {"dual taps=14", {"--dual", "taps=14"}},
        {"dual taps=21", {"--dual", "taps=21"}},
        {"nonneg rl (default)", {"--nonnegative"}},
        {"nonneg rl, 40 it", {"--nonnegative", "--iterations", "40"}},
        {"nonneg rl, refine s", {"--nonnegative", "--refine", "s"}},
        {"nonneg rl, refine none", {"--nonnegative", "--refine", "none"}},
        {"nonneg l2, refine none",
         {"--nonnegative", "--nonnegative-method", "l2", "--refine", "none"}},
        {"nonneg pg (gram weight)", {"--nonnegative", "--nonnegative-method", "pg"}},
        {"nonneg pg, weight none",
         {"--nonnegative", "--nonnegative-method", "pg", "--weight", "none"}},
    };
    for (const auto& [name, options] : runs) {
        if (!only.empty() && only.find("," + name + ",") == std::string::npos) continue;
        double best = 1e30, mem = 0;
        for (int r = 0; r < repeat; ++r) {
            const auto [t, rss] =
                run_convert(cli, dir + "/manifest.json", dir + "/bench.nfl", options, threads);
            best = std::min(best, t);
            mem = std::max(mem, rss);
        }
        // The solver's iterations and residuals, from the file's provenance (format/SPEC.md).
        const Provenance pv = LightField::load(dir + "/bench.nfl").header().provenance;
        char solve[96] = "-";
        if (!pv.nonnegative_method.empty())
            std::snprintf(solve, sizeof solve, "%s %d it, res %.1e%s, meas %.2e",
                          pv.nonnegative_method.c_str(), pv.nonnegative_iterations,
                          pv.nonnegative_residual, pv.nonnegative_converged ? "" : " (not conv.)",
                          pv.nonnegative_measurement_residual);
        std::printf("%-26s %10.3f %10.2f %10.0f %13.3f%% %13.3f%%  %s\n",
                    ("convert, " + name).c_str(), best, best / t_read, mem,
                    100 * wall_error(dir + "/bench.nfl", 1.2),
                    100 * wall_error(dir + "/bench.nfl", 3.0), solve);
        std::fflush(stdout);
    }
    std::printf(
        "# wall err: RMS of (converted - closed form) within 14 deg, in %% of the peak "
        "(docs/DESIGN.md §6)\n");
    return 0;
}
