// ParaView Catalyst in situ (docs/catalyst.md): a Catalyst script of ParaView 5.11 (the V2 form:
// paraview.simple, a TrivialProducer named "input", catalyst_execute(info)) receives the state as
// the channel "input", a multiblock of a snapshot's datasets (grains, contacts, pores, walls: the
// same arrays and field data as the files, plus the field data string "stage"), and no file is
// written for it. The script decides what to do: render, write extracts, run the plugin's filters.
#pragma once

#include <filesystem>
#include <string>

#include <vtkNew.h>

#include "engine/core/simulation.hpp"

class vtkCPProcessor;

namespace quicksand::catalyst {

class CatalystPipeline {
 public:
  // Loads the script; std::invalid_argument naming it when it is missing or Catalyst cannot load
  // it (ParaView prints the Python error on stderr).
  explicit CatalystPipeline(const std::filesystem::path& script);
  ~CatalystPipeline();
  CatalystPipeline(const CatalystPipeline&) = delete;
  CatalystPipeline& operator=(const CatalystPipeline&) = delete;

  // Hands the state (of `stage`: "compression", "shear" or "run") to the script if it asks for
  // this step; false once the script has failed, with failure() saying where.
  bool execute(const Simulation& s, const std::string& stage);
  const std::string& failure() const { return failure_; }
  std::size_t executions() const { return executions_; }

 private:
  std::filesystem::path script_;
  vtkNew<vtkCPProcessor> processor_;
  std::string failure_;
  std::size_t executions_ = 0;
};

}  // namespace quicksand::catalyst
