// The renderer's accuracy against time: photon-mapped disk wall at 1.2 m against the
// closed form for growing photon counts (k = N/1000), and photons traced per second for the
// wall scene and the Cornell room (the luminaire inside it, interreflection on), with the
// split between light-field sampling and Embree traversal.
// Usage: bench_renderer [--max-photons N] [--dir D]
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <tuple>

#include "nearfield/converter.h"
#include "nearfield/light_field.h"
#include "nearfield/renderer/photon_map.h"
#include "nearfield/simulator/luminaire.h"
#include "nearfield/simulator/planar_rig.h"

using namespace nearfield;
using clk = std::chrono::steady_clock;

int main(int argc, char** argv) {
    std::uint64_t max_photons = 100'000'000;
    std::string dir = "/tmp/nearfield-bench-renderer";
    for (int i = 1; i < argc; ++i) {
        if (!std::strcmp(argv[i], "--max-photons") && i + 1 < argc)
            max_photons = std::strtoull(argv[++i], nullptr, 10);
        else if (!std::strcmp(argv[i], "--dir") && i + 1 < argc)
            dir = argv[++i];
        else {
            std::fprintf(stderr, "usage: bench_renderer [--max-photons N] [--dir D]\n");
            return 2;
        }
    }
    const auto disk = make_disk(0.05, 1.0);
    simulate_planar(*disk, planar_preset("small", *disk), dir);
    convert_acquisition(dir + "/manifest.json", dir + "/disk.nfl");
    const LightField lf = LightField::load(dir + "/disk.nfl");

    std::printf(
        "# accuracy against time: disk wall at 1.2 m, photon map vs closed form within 14 deg (2 "
        "threads)\n");
    std::printf("%12s %8s %10s %12s %12s %14s\n", "photons", "k", "seconds", "M photons/s",
                "RMS % peak", "max % peak");
    const Scene wall = wall_scene(1.2);
    const RenderPlan plan = analyse_scene(wall, 100.0);
    WallMap closed = make_wall(1.2);
    {
        const auto xs = closed.xs(), ys = closed.ys();
        for (int y = 0; y < closed.ny; ++y)
            for (int x = 0; x < closed.nx; ++x)
                closed.values[std::size_t(y) * std::size_t(closed.nx) + std::size_t(x)] =
                    disk_irradiance_closed_form(0.05, 1.0, 1.2,
                                                std::hypot(xs[std::size_t(x)], ys[std::size_t(y)]));
    }
    for (const std::uint64_t n :
         {1'000'000ull, 3'000'000ull, 10'000'000ull, 30'000'000ull, 100'000'000ull}) {
        if (n > max_photons) break;
        const int k = int(std::max<std::uint64_t>(100, n / 1000));
        const auto t0 = clk::now();
        PhotonStats st;
        const auto rec = trace_photons(lf, wall, plan, n, 1, &st);
        WallMap w = make_wall(1.2);
        estimate_wall(rec, 0, k, w);
        const double sec = std::chrono::duration<double>(clk::now() - t0).count();
        const WallError e = compare_walls(w, closed, 14.0);
        std::printf("%12llu %8d %10.2f %12.2f %12.3f %14.3f\n", (unsigned long long)n, k, sec,
                    n / sec / 1e6, 100 * e.rms_rel_peak, 100 * e.max_rel_peak);
        std::fflush(stdout);
    }

    std::printf("\n# photons traced per second, 2e6 photons each, thread time split\n");
    std::printf("%-28s %12s %14s %14s %10s\n", "scene", "M photons/s", "sampling s",
                "Embree+shade s", "stored");
    Scene cornell = load_gltf(
        std::string(NEARFIELD_SHARED_DIR) + "/data/gltf/CornellBox_bevy/glTF-Binary/CornellBox.glb",
        0.001);
    // The luminaire inside the room near its open front (z = 0), looking at the back wall
    // (−z): rotated 180° about y, at (−0.278, 0.274, −0.02) m. (Its light field starts on S,
    // 0.30 m in front of it, still inside the room.)
    cornell.luminaire_to_world = {-1, 0, 0, -0.278, 0, 1, 0, 0.274, 0, 0, -1, -0.02, 0, 0, 0, 1};
    cornell.has_luminaire = true;
    for (const auto& [name, scene] :
         {std::pair<std::string, const Scene*>{"wall at 1.2 m", &wall},
          std::pair<std::string, const Scene*>{"Cornell room (bevy)", &cornell}}) {
        const RenderPlan p = analyse_scene(*scene, 100.0);
        PhotonStats st;
        const auto t0 = clk::now();
        const auto rec = trace_photons(lf, *scene, p, 2'000'000, 1, &st);
        const double sec = std::chrono::duration<double>(clk::now() - t0).count();
        std::printf("%-28s %12.2f %14.2f %14.2f %10zu   plan: %s\n", name.c_str(), 2.0 / sec,
                    st.seconds_sampling, st.seconds_tracing, rec.size(), p.describe().c_str());
    }

    // Only the effects a scene calls for, timed: the glTF mirror scene and the same scene
    // with the mirror made diffuse (tests/data/scenes), each with the plan analyse_scene
    // makes, and each with one effect forced off.
    std::printf("\n# effects and their cost: 4e6 photons each (2 threads)\n");
    std::printf("%-44s %10s %10s %12s %12s   %s\n", "scene, plan", "seconds", "x first", "M rays",
                "rays/photon", "plan");
    double first = 0;
    const std::string scenes = std::string(NEARFIELD_SOURCE_DIR) + "/tests/data/scenes/";
    const Scene mirror = load_gltf(scenes + "mirror_wall.gltf"),
                matte = load_gltf(scenes + "mirror_wall_diffuse.gltf");
    RenderPlan pm = analyse_scene(mirror, 100.0), pd = analyse_scene(matte, 100.0);
    pm.caustic_photons = 4'000'000;  // as `render` plans it: a caustic map from as many photons
    RenderPlan pm_global = pm, pm_nospec = pm, pd_direct = pd;
    pm_global.caustic_photons = 0;
    pm_nospec.specular = false;
    pd_direct.interreflection = false;
    for (const auto& [name, scene, plan] :
         {std::tuple<const char*, const Scene*, const RenderPlan*>{"mirror, as planned", &mirror,
                                                                   &pm},
          {"mirror made diffuse, as planned", &matte, &pd},
          {"mirror, --caustic-photons 0", &mirror, &pm_global},
          {"mirror, --specular off", &mirror, &pm_nospec},
          {"mirror made diffuse, --interreflection off", &matte, &pd_direct}}) {
        PhotonStats st, cs;
        const auto t0 = clk::now();
        trace_photons(lf, *scene, *plan, 4'000'000, 1, &st);
        trace_caustic_photons(lf, *scene, *plan, 1, &cs);
        const double sec = std::chrono::duration<double>(clk::now() - t0).count();
        if (first == 0) first = sec;
        std::printf("%-44s %10.2f %10.2f %12.2f %12.2f   %s\n", name, sec, sec / first,
                    (st.rays + cs.rays) / 1e6, double(st.rays + cs.rays) / 4e6,
                    plan->describe().c_str());
    }
    std::printf("(rays/photon: per global photon, the caustic pass's rays included)\n");
    return 0;
}
