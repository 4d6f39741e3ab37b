#include "catalyst/catalyst_pipeline.hpp"

#include <vtkCPDataDescription.h>
#include <vtkCPInputDataDescription.h>
#include <vtkCPProcessor.h>
#include <vtkCPPythonScriptV2Pipeline.h>
#include <vtkDataSet.h>
#include <vtkFieldData.h>
#include <vtkInformation.h>
#include <vtkMultiBlockDataSet.h>
#include <vtkPythonInterpreter.h>
#include <vtkStringArray.h>

#include <stdexcept>

#include "export/datasets.hpp"

namespace quicksand::catalyst {

namespace {

vtkSmartPointer<vtkMultiBlockDataSet> channel(const Simulation& s, const std::string& stage) {
  const std::vector<vtk_export::SnapshotBlock> blocks = vtk_export::snapshot_blocks(s);
  auto data = vtkSmartPointer<vtkMultiBlockDataSet>::New();
  data->SetNumberOfBlocks(static_cast<unsigned>(blocks.size()));
  for (unsigned b = 0; b < blocks.size(); ++b) {
    data->SetBlock(b, blocks[b].data);
    data->GetMetaData(b)->Set(vtkCompositeDataSet::NAME(), blocks[b].name);
  }
  vtkNew<vtkStringArray> name;
  name->SetName("stage");
  name->InsertNextValue(stage);
  data->GetFieldData()->AddArray(name);
  return data;
}

}  // namespace

CatalystPipeline::CatalystPipeline(const std::filesystem::path& script) : script_(script) {
  if (!std::filesystem::is_regular_file(script))
    throw std::invalid_argument(script.string() + ": no such Catalyst script");
  if (!processor_->Initialize())
    throw std::invalid_argument(script.string() + ": ParaView Catalyst could not start");
  // Catalyst imports the script at its first call: its syntax is checked here, before any step.
  const std::string compile = "compile(open(r'''" + script.string() + "''', encoding='utf-8').read(), r'''" +
                              script.string() + "''', 'exec')";
  vtkNew<vtkCPPythonScriptV2Pipeline> pipeline;
  if (vtkPythonInterpreter::RunSimpleString(compile.c_str()) != 0 || !pipeline->Initialize(script.string().c_str()))
    throw std::invalid_argument(script.string() + ": Catalyst could not load the script (expected a "
                                "ParaView 5.11 Catalyst script with catalyst_execute(info); its "
                                "Python error is above)");
  processor_->AddPipeline(pipeline);
}

CatalystPipeline::~CatalystPipeline() { processor_->Finalize(); }

bool CatalystPipeline::execute(const Simulation& s, const std::string& stage) {
  if (!failure_.empty()) return false;
  vtkNew<vtkCPDataDescription> description;
  description->AddInput("input");
  description->SetTimeData(s.time, s.step);
  if (!processor_->RequestDataDescription(description)) return true;
  description->GetInputDescriptionByName("input")->SetGrid(channel(s, stage));
  ++executions_;
  if (processor_->CoProcess(description)) return true;
  failure_ = script_.string() + ": the Catalyst script failed at step " + std::to_string(s.step) +
             " (its Python error is above)";
  return false;
}

}  // namespace quicksand::catalyst
