"""The Quicksand ParaView plugin, headless in pvbatch: load it, open a run directory, apply the
stress and coordination filters with a box and over the whole sample, and the window map, check
every value that expected.json gives, save a screenshot.

usage: pvbatch plugin_test.py PLUGIN RUN.pvd EXPECTED.json SCREENSHOT.png

expected.json comes with the run: hand-computed for the tiny assembly (write_tiny_assembly), the
engine's own measurements for an engine run (write_engine_run). Exit status 2 means a value was
wrong or the script itself failed (the retrying wrapper never retries that); any other failure
is a crash worth another try.
"""
import json
import math
import os
import sys
import traceback

from paraview import servermanager
from paraview.simple import (LoadPlugin, PVDReader, ExtractBlock, Show, Render, ResetCamera,
                             GetActiveViewOrCreate, SaveScreenshot, ColorBy)


def fail_without_retry(kind, value, trace):
    """An error in this script is no flaky X connection: exit 2 at once (see _exit below)."""
    traceback.print_exception(kind, value, trace)
    sys.stderr.flush()
    os._exit(2)


sys.excepthook = fail_without_retry
plugin, run_file, expected_file, screenshot = sys.argv[1:5]
with open(expected_file) as f:
    expected = json.load(f)
tolerance = expected["tolerance"]
LoadPlugin(plugin, remote=False, ns=globals())
failures = []
checked = 0


def expect(what, got, want):
    global checked
    checked += 1
    if not abs(got - want) <= tolerance * max(1e-300, abs(want)) and got != want:
        failures.append(f"{what}: got {got!r}, expected {want!r}")


def fetch(proxy):
    """The filter's output here; the one dataset of a composite (Extract Block makes one)."""
    data = servermanager.Fetch(proxy)
    if data.IsA("vtkCompositeDataSet"):
        it = data.NewIterator()
        it.InitTraversal()
        data = it.GetCurrentDataObject()
    return data


def expect_fields(proxy, group):
    """Every value of expected[group] against the field data array of that name."""
    data = fetch(proxy)
    for name, want in expected.get(group, {}).items():
        array = data.GetFieldData().GetArray(name)
        if array is None:
            failures.append(f"{group}: no field data array {name}")
        else:
            expect(f"{group}.{name}", array.GetComponent(0, 0), want)


run = PVDReader(FileName=run_file)
grains = ExtractBlock(Input=run, Selectors=["/Root/grains"])
contacts = ExtractBlock(Input=run, Selectors=["/Root/contacts"])
# As in the GUI, a filter is created on data already read: its region then starts on the input's
# bounds, as Clip's does.
grains.UpdatePipeline()
contacts.UpdatePipeline()

stress = QuicksandStress(Input=contacts)  # noqa: F821 (defined by LoadPlugin)
coordination = QuicksandCoordination(Input=grains, Contacts=contacts)  # noqa: F821
for prop, name in (("ContactPointArray", "contact_point"), ("BranchArray", "branch"),
                   ("NormalForceArray", "normal_force"),
                   ("TangentialForceArray", "tangential_force"), ("WallArray", "wall")):
    if stress.GetPropertyValue(prop) != name:
        failures.append(f"{prop} defaults to {stress.GetPropertyValue(prop)!r}, not {name!r}")
stress.Region = "Box"
bounds = contacts.GetDataInformation().GetBounds()
if list(stress.Region.Position) != [bounds[0], bounds[2], bounds[4]]:
    failures.append(f"the box starts at {list(stress.Region.Position)}, not the input's corner")

for proxy in (stress, coordination):
    proxy.Region = "Box"
    proxy.Region.Position = expected["box"]["position"]
    proxy.Region.Length = expected["box"]["length"]
expect_fields(stress, "box_stress")
expect_fields(coordination, "box_coordination")
stress.WholeSample = 1
coordination.WholeSample = 1
expect_fields(stress, "whole_stress")
expect_fields(coordination, "whole_coordination")

windows = expected["window_map"]
window_map = QuicksandWindowMap(Input=grains, Contacts=contacts)  # noqa: F821
window_map.WindowCount = windows["count"]
window_map.Overlap = windows["overlap"]
window_map.Bounds = windows["bounds"]
image = fetch(window_map)
for name, values in windows["cells"].items():
    array = image.GetCellData().GetArray(name)
    for w, want in enumerate(values):
        expect(f"window {w} {name}", array.GetValue(w), want)

view = GetActiveViewOrCreate("RenderView")
view.ViewSize = [640, 480]
shown = Show(coordination, view)
shown.SetRepresentationType("Point Gaussian")
shown.ScaleByArray = 1  # every grain at its own radius
shown.SetScaleArray = ["POINTS", "radius"]
shown.UseScaleFunction = 0
shown.GaussianRadius = 1.0
ColorBy(shown, ("POINTS", "contact_count"))
map_shown = Show(window_map, view)
map_shown.SetRepresentationType("Outline")
ResetCamera(view)
Render(view)
SaveScreenshot(screenshot, view, ImageResolution=[640, 480])

if failures:
    print("\n".join(failures), flush=True)
    # Skips the interpreter's teardown: closing the render window there can raise an X error
    # whose handler exits with 1, which the wrapper would take for a flaky X and retry.
    os._exit(2)
print(f"plugin test passed: {checked} values as expected")
