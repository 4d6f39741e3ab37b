// Writes the tiny assembly (tiny_assembly.h) as a run directory, run.pvd listing one snapshot
// .vtm of the grains and contacts blocks, and expected.json with its hand-computed values, for
// the ParaView plugin test (plugin_test.py).
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "tiny_assembly.h"
#include "vtkCompositeDataSet.h"
#include "vtkInformation.h"
#include "vtkMultiBlockDataSet.h"
#include "vtkNew.h"
#include "vtkXMLMultiBlockDataWriter.h"

namespace {
using quicksand::test::StressFromSum;
namespace tiny = quicksand::test;

nlohmann::json Expected() {
  const auto box = StressFromSum(tiny::grain_contacts_fb, tiny::box_volume);
  const auto whole = StressFromSum(tiny::all_contacts_fb, tiny::sample_volume);
  // The windows of window_map_test.cxx: [0, 0.8], [0.6, 1.4], [1.2, 2] along x, V = 4, holding
  // c1 and grains 0, 2; c0 and grain 1; grains 1, 3, 4.
  const auto window0 = StressFromSum(tiny::c1_fb, 4.0);
  const double c0_fb[9] = {1.8, 0.0, 0.0, 0.45, 0.0, 0.0, 0.0, 0.0, 0.0};
  const auto window1 = StressFromSum(c0_fb, 4.0);
  const double* b = tiny::box_bounds;
  return {
      {"tolerance", 1e-12},
      {"box",
       {{"position", {b[0], b[2], b[4]}}, {"length", {b[1] - b[0], b[3] - b[2], b[5] - b[4]}}}},
      {"box_stress",
       {{"p_eff", box.p},
        {"q_eff", box.q},
        {"region_volume", tiny::box_volume},
        {"contacts_in_region", 2}}},
      {"box_coordination", {{"cn", tiny::box_cn}, {"cn_mech", tiny::box_cn_mech}}},
      {"whole_stress", {{"p_eff", whole.p}, {"q_eff", whole.q}}},
      {"whole_coordination", {{"cn", tiny::sample_cn}, {"cn_mech", tiny::sample_cn_mech}}},
      {"window_map",
       {{"count", {3, 1, 1}},
        {"overlap", 0.25},
        {"bounds", {0.0, 2.0, 0.0, 2.5, 0.0, 2.0}},
        {"cells",
         {{"p_eff", {window0.p, window1.p, 0.0}},
          {"q_eff", {window0.q, window1.q, 0.0}},
          {"cn", {1.5, 1.0, 1.0 / 3.0}}}}}},
  };
}
}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: write_tiny_assembly <run folder>\n";
    return 1;
  }
  const std::filesystem::path run = argv[1];
  std::filesystem::create_directories(run / "snapshots");
  const tiny::TinyAssembly a = tiny::MakeTinyAssembly();
  vtkNew<vtkMultiBlockDataSet> snapshot;
  snapshot->SetNumberOfBlocks(2);
  snapshot->SetBlock(0, a.grains);
  snapshot->GetMetaData(0u)->Set(vtkCompositeDataSet::NAME(), "grains");
  snapshot->SetBlock(1, a.contacts);
  snapshot->GetMetaData(1u)->Set(vtkCompositeDataSet::NAME(), "contacts");
  vtkNew<vtkXMLMultiBlockDataWriter> writer;
  writer->SetInputData(snapshot);
  writer->SetFileName((run / "snapshots" / "step_0000000000.vtm").c_str());
  writer->SetDataModeToBinary();  // as the export writes (export/snapshot_writer.cpp says why)
  writer->SetCompressorTypeToZLib();
  std::ofstream pvd(run / "run.pvd");
  pvd << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"1.0\">\n  <Collection>\n"
      << "    <DataSet timestep=\"0.25\" file=\"snapshots/step_0000000000.vtm\"/>\n"
      << "  </Collection>\n</VTKFile>\n";
  std::ofstream expected(run / "expected.json");
  expected << Expected().dump(2) << "\n";
  if (!writer->Write() || !pvd || !expected) {
    std::cerr << "cannot write the tiny run in " << run << "\n";
    return 1;
  }
  return 0;
}
