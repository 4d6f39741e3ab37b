"""The ParaView plugin's memory stays flat over a run's snapshots: pvbatch opens a run directory,
applies the stress filter (whole sample), the coordination filter over a box and the window map,
renders the grains coloured by coordination, and steps through every snapshot three times. The
resident memory (VmRSS) after the third pass may exceed the first pass's by at most the limit:
a filter that kept each time's output, or a reader that kept each file, grows it every pass.

usage: pvbatch plugin_memory_test.py PLUGIN RUN.pvd [LIMIT_MB]

Exit status 2 when it grew or the script failed (the retrying wrapper never retries that).
"""
import os
import sys
import traceback

from paraview import servermanager
from paraview.simple import (LoadPlugin, PVDReader, ExtractBlock, Show, Render, ResetCamera,
                             GetActiveViewOrCreate, GetAnimationScene, ColorBy)


def fail_without_retry(kind, value, trace):
    traceback.print_exception(kind, value, trace)
    sys.stderr.flush()
    os._exit(2)


def resident_mb():
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024
    raise RuntimeError("no VmRSS in /proc/self/status")


sys.excepthook = fail_without_retry
plugin, run_file = sys.argv[1:3]
limit = float(sys.argv[3]) if len(sys.argv) > 3 else 5.0
LoadPlugin(plugin, remote=False, ns=globals())
run = PVDReader(FileName=run_file)
times = list(run.TimestepValues)
if len(times) < 5:
    raise RuntimeError(f"{run_file}: {len(times)} snapshots, expected at least 5 to step through")
grains = ExtractBlock(Input=run, Selectors=["/Root/grains"])
contacts = ExtractBlock(Input=run, Selectors=["/Root/contacts"])
pores = ExtractBlock(Input=run, Selectors=["/Root/pores"])
grains.UpdatePipeline(times[0])
contacts.UpdatePipeline(times[0])
pores.UpdatePipeline(times[0])
stress = QuicksandStress(Input=contacts, WholeSample=1)  # noqa: F821 (defined by LoadPlugin)
coordination = QuicksandCoordination(Input=grains, Contacts=contacts)  # noqa: F821
coordination.Region = "Box"
window_map = QuicksandWindowMap(Input=grains, Contacts=contacts, WindowCount=[3, 3, 3])  # noqa: F821
water = QuicksandPoreWater(Input=pores)  # noqa: F821
water.Region = "Sphere"
view = GetActiveViewOrCreate("RenderView")
view.ViewSize = [320, 240]
shown = Show(coordination, view)
ColorBy(shown, ("POINTS", "contact_count"))
ResetCamera(view)
scene = GetAnimationScene()
scene.UpdateAnimationUsingDataTimeSteps()

after = []
for _ in range(3):
    for t in times:
        scene.AnimationTime = t
        for proxy in (stress, window_map, water):
            proxy.UpdatePipeline(t)
        Render(view)
    after.append(resident_mb())
water_data = servermanager.Fetch(water)
if water_data.IsA("vtkCompositeDataSet"):
    it = water_data.NewIterator()
    it.InitTraversal()
    water_data = it.GetCurrentDataObject()
cells = water_data.GetFieldData().GetArray("cells_in_region")
if cells is None or not cells.GetValue(0) > 0:
    print("Quicksand Pore Water found no cell in its sphere", flush=True)
    os._exit(2)
print(f"{len(times)} snapshots, resident memory after each pass: "
      + ", ".join(f"{mb:.1f} MB" for mb in after), flush=True)
if after[2] - after[0] > limit:
    print(f"memory grew by {after[2] - after[0]:.1f} MB from the first pass to the third, "
          f"more than {limit} MB", flush=True)
    os._exit(2)
print("plugin memory test passed", flush=True)
os._exit(0)  # skips the teardown's X errors (see plugin_test.py)
