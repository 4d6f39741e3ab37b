// The cost of the run directory's VTK output on the 14000-grain packing with pore water
// (Nc = 33): writing one snapshot (grains, contacts, pores, walls, .vtm, run.pvd) and rendering a
// 1024x768 frame of it, medians of --repeats runs. Prints `RESULT {json}`. A benchmark, not a test.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <vtkRenderWindow.h>

#include "engine/core/contact_records.hpp"
#include "engine/scene/packing_file.hpp"
#include "engine/core/pore_water_term.hpp"
#include "engine/io/series.hpp"
#include "engine/core/simulation.hpp"
#include "export/snapshot_writer.hpp"
#include "render/frame.hpp"
#include "render/headless.hpp"
#include "render/run_reader.hpp"

namespace {

using Clock = std::chrono::steady_clock;

// The process's CPU seconds (all threads: llvmpipe renders on several), which a machine busy with
// other work inflates less than the wall-clock seconds.
double cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

struct Timing {
  double wall, cpu;  // medians, s
};

template <class F>
Timing median_seconds(int repeats, F&& f) {
  std::vector<double> wall, cpu;
  for (int k = 0; k < repeats; ++k) {
    const auto start = Clock::now();
    const double cpu_start = cpu_seconds();
    f();
    cpu.push_back(cpu_seconds() - cpu_start);
    wall.push_back(std::chrono::duration<double>(Clock::now() - start).count());
  }
  std::sort(wall.begin(), wall.end());
  std::sort(cpu.begin(), cpu.end());
  return {wall[wall.size() / 2], cpu[cpu.size() / 2]};
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Snapshot writing and frame rendering on the peers' benchmark packing"};
  std::string packing, out = (std::filesystem::temp_directory_path() / "quicksand-snapshot-bench").string();
  int repeats = 5;
  app.add_option("--packing", packing, "packing file (x y z r, header Lx= Ly= Lz=)")->required();
  app.add_option("--repeats", repeats, "repetitions (the median is reported)")->check(CLI::PositiveNumber);
  app.add_option("-o,--output", out, "scratch run directory (replaced)");
  CLI11_PARSE(app, argc, argv);

  return quicksand::render::with_display(argc, argv, [&](void* display) {
    const quicksand::PackingFile file = quicksand::read_packing(packing);
    quicksand::Simulation sim;
    sim.material = {1e6, 1e6, 0.2, 0.2, 0.0, 1.0};
    double r_min = 1e300;
    for (std::size_t k = 0; k < file.grains.size(); ++k) {
      sim.grains.add(static_cast<std::int64_t>(k), file.grains[k].position, file.grains[k].radius, 3000);
      r_min = std::min(r_min, file.grains[k].radius);
    }
    sim.box = quicksand::Box::around({0, 0, 0}, file.box.value());
    sim.dt = 1e-7;
    sim.skin = 0.1 * r_min;
    sim.prepare();
    sim.force_terms.push_back(quicksand::PoreWaterTerm::build({10e6, 33, 1}, sim.grains, sim.box, nullptr));
    sim.refresh_forces();
    for (int k = 0; k < 20; ++k) sim.advance();  // friction springs and pore pressures

    const Timing records = median_seconds(repeats, [&] {
      return quicksand::contact_records(sim).size() + quicksand::pore_records(sim).size();
    });
    std::filesystem::remove_all(out);
    quicksand::vtk_export::SnapshotWriter writer(out, false);
    const Timing write = median_seconds(repeats, [&] { writer.write(sim); });
    std::uintmax_t bytes = 0;
    for (const auto& f : std::filesystem::recursive_directory_iterator(out / std::filesystem::path("snapshots")))
      if (f.is_regular_file()) bytes += f.file_size();

    const auto entries = quicksand::render::read_run_collection(out);
    quicksand::render::SnapshotData snap;
    const Timing read = median_seconds(repeats, [&] { snap = quicksand::render::read_snapshot(entries.back().vtm); });
    const auto window = quicksand::render::offscreen_window(display);
    quicksand::render::FrameOptions options;  // pore_pressure, cut along y, 1024x768
    const std::filesystem::path png = std::filesystem::path(out) / "frame.png";
    quicksand::render::render_frame(snap, options, window, png);  // first frame: shader compilation
    const Timing render = median_seconds(repeats, [&] { quicksand::render::render_frame(snap, options, window, png); });

    nlohmann::json r;
    r["grains"] = sim.grains.size();
    r["contacts"] = quicksand::contact_records(sim).size();
    r["pore_cells"] = quicksand::pore_records(sim).size();
    r["snapshot_bytes"] = bytes;
    r["records_s"] = records.wall;  // part of writing: the engine's contact and pore-cell records
    r["write_snapshot_s"] = write.wall;
    r["write_snapshot_cpu_s"] = write.cpu;
    r["read_snapshot_s"] = read.wall;
    r["render_frame_1024x768_s"] = render.wall;
    r["render_frame_1024x768_cpu_s"] = render.cpu;
    r["repeats"] = repeats;
    std::cout << "RESULT " << r.dump() << "\n";
    return 0;
  });
}
