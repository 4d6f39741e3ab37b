// Writes the tiny assembly (tiny_assembly.h) as a snapshot's grains.vtp and contacts.vtp, in
// the run directory's format (appended binary, Float64), for the ParaView plugin test.
#include "tiny_assembly.h"

#include "vtkNew.h"
#include "vtkXMLPolyDataWriter.h"

#include <filesystem>
#include <iostream>
#include <string>

int main(int argc, char** argv)
{
  if (argc != 2)
  {
    std::cerr << "usage: write_tiny_assembly <folder>\n";
    return 1;
  }
  const quicksand::test::TinyAssembly a = quicksand::test::MakeTinyAssembly();
  const std::string folder = argv[1];
  std::filesystem::create_directories(folder);
  for (const auto& [name, data] : { std::pair{ "grains.vtp", a.grains.Get() },
         std::pair{ "contacts.vtp", a.contacts.Get() } })
  {
    vtkNew<vtkXMLPolyDataWriter> writer;
    writer->SetInputData(data);
    writer->SetFileName((folder + "/" + name).c_str());
    writer->SetDataModeToAppended();
    writer->SetCompressorTypeToZLib();
    if (!writer->Write())
    {
      std::cerr << "cannot write " << folder << "/" << name << "\n";
      return 1;
    }
  }
  return 0;
}
