"""A Catalyst script for `quicksand run SCENE --catalyst examples/catalyst/stress_and_frame.py`
(docs/catalyst.md): at every call, the Christoffersen stress of the central box of half the box's
side, by the plugin's Quicksand Stress filter, is appended to stress.csv, and a frame of the pore
cells cut through the box's centre and coloured by pore pressure (the grains' speed in a dry
stage) is saved as frame_STEP.png.

Environment: QUICKSAND_PLUGIN, the plugin's QuicksandFilters.so (build/lib/paraview-5.11/plugins/
QuicksandFilters/); QUICKSAND_CATALYST_OUT, the output folder (default catalyst/ in the working
directory); QUICKSAND_CATALYST_FRAMES=0 leaves the frames out; QUICKSAND_CATALYST_LIVE=1 also offers the run to a ParaView GUI (Catalyst > Connect,
port 22222). Rendering needs an X display: `xvfb-run -a quicksand run ...` on a machine without one.
"""
import os

from paraview import catalyst
from paraview.simple import (ColorBy, ExtractBlock, GetActiveViewOrCreate, Hide, LoadPlugin, ResetCamera,
                             SaveScreenshot, Show, Slice, TrivialProducer)

OUT = os.environ.get("QUICKSAND_CATALYST_OUT", "catalyst")
FRAMES = os.environ.get("QUICKSAND_CATALYST_FRAMES", "1") != "0"
os.makedirs(OUT, exist_ok=True)
LoadPlugin(os.environ["QUICKSAND_PLUGIN"], remote=False, ns=globals())

options = catalyst.Options()
if os.environ.get("QUICKSAND_CATALYST_LIVE") == "1":
    options.EnableCatalystLive = 1
    options.CatalystLiveURL = "localhost:22222"

run = TrivialProducer(registrationName="input")  # the channel quicksand hands over
contacts = ExtractBlock(Input=run, Selectors=["/Root/contacts"])
stress = QuicksandStress(Input=contacts)  # noqa: F821 (defined by LoadPlugin)
stress.Region = "Box"
# The filter's field data: p', q', the contacts counted and the tensor (row by row, Pa).
STRESS_COLUMNS = ("p_eff", "q_eff", "contacts_in_region") + tuple(f"sigma_{i}{j}" for i in "xyz" for j in "xyz")
view = GetActiveViewOrCreate("RenderView")
view.ViewSize = [480, 360]
shown = {}


def field(data, name):
    return data.GetFieldData().GetArray(name)


def central_box(size):
    """The central box of half the box's side (the homogeneity measure's, docs/physics.md)."""
    stress.Region.Position = [0.25 * size.GetComponent(0, a) for a in range(3)]
    stress.Region.Length = [0.5 * size.GetComponent(0, a) for a in range(3)]


def output(proxy):
    """A filter's output in this process, without the copy servermanager.Fetch makes."""
    proxy.UpdatePipeline()
    return proxy.GetClientSideObject().GetOutputDataObject(0)


def write_stress(step, time, stage):
    values = output(stress)
    if values.IsA("vtkCompositeDataSet"):
        it = values.NewIterator()
        it.InitTraversal()
        values = it.GetCurrentDataObject()
    path = os.path.join(OUT, "stress.csv")
    new = not os.path.exists(path)
    with open(path, "a") as f:
        if new:
            f.write("step,time,stage," + ",".join(STRESS_COLUMNS) + "\n")
        fields = values.GetFieldData()
        tensor = fields.GetArray("effective_stress")
        row = [repr(fields.GetArray(c).GetComponent(0, 0)) for c in STRESS_COLUMNS[:3]]
        row += [repr(tensor.GetComponent(0, k)) for k in range(9)]
        f.write(f"{step},{time!r},{stage}," + ",".join(row) + "\n")


def draw(step, wet, size):
    """The pore cells cut at mid-height (wet), else the grains as points."""
    block = "pores" if wet else "grains"
    if block not in shown:
        for other, _ in shown.values():
            Hide(other, view)
        source = ExtractBlock(Input=run, Selectors=[f"/Root/{block}"])
        if wet:
            source = Slice(Input=source)
            source.SliceType.Normal = [0.0, 0.0, 1.0]
        shown[block] = (source, Show(source, view))
        ColorBy(shown[block][1], ("CELLS", "pore_pressure") if wet else ("POINTS", "velocity", "Magnitude"))
        shown[block][1].SetScalarBarVisibility(view, True)
    source, display = shown[block]
    if wet:
        source.SliceType.Origin = [0.5 * size.GetComponent(0, a) for a in range(3)]
    display.RescaleTransferFunctionToDataRange(False, True)
    ResetCamera(view)
    SaveScreenshot(os.path.join(OUT, f"frame_{step:010d}.png"), view, ImageResolution=[480, 360])


def catalyst_execute(info):
    data = output(run)
    grains = data.GetBlock(0)
    stage = data.GetFieldData().GetAbstractArray("stage").GetValue(0)
    wet = any(data.GetMetaData(b).Get(data.NAME()) == "pores" for b in range(data.GetNumberOfBlocks()))
    size = field(grains, "box_size")
    central_box(size)
    write_stress(info.timestep, info.time, stage)
    if FRAMES:
        draw(info.timestep, wet, size)
