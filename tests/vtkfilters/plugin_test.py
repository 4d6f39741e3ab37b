"""The Quicksand ParaView plugin, headless in pvbatch: load it, apply the stress, coordination and
window-map filters with a box to a snapshot, check the values, save a screenshot.

usage: pvbatch plugin_test.py PLUGIN GRAINS.vtp CONTACTS.vtp SCREENSHOT.png

The snapshot is the tiny assembly (tests/vtkfilters/tiny_assembly.h) and the values are its
hand-computed ones. Exit status 2 means a value was wrong or the script itself failed (the
retrying wrapper never retries that); anything else that is not 0 is a crash worth another try.
"""
import math
import os
import sys
import traceback

from paraview import servermanager
from paraview.simple import (LoadPlugin, XMLPolyDataReader, Show, Render, ResetCamera,
                             GetActiveViewOrCreate, SaveScreenshot, ColorBy)



def fail_without_retry(kind, value, trace):
    """An error in this script is no flaky X connection: exit 2 at once (see _exit below)."""
    traceback.print_exception(kind, value, trace)
    sys.stderr.flush()
    os._exit(2)


sys.excepthook = fail_without_retry
plugin, grains_file, contacts_file, screenshot = sys.argv[1:5]
LoadPlugin(plugin, remote=False, ns=globals())

failures = []


def expect(what, got, want, tolerance=1e-12):
    if not abs(got - want) <= tolerance * max(1.0, abs(want)):
        failures.append(f"{what}: got {got!r}, expected {want!r}")


def field(proxy, name, component=0):
    data = servermanager.Fetch(proxy)
    array = data.GetFieldData().GetArray(name)
    if array is None:
        failures.append(f"no field data array {name}")
        return math.nan
    return array.GetComponent(0, component)


def invariants(fb, volume):
    """p and q (q^2 = 3 J2, equal to Eq. 2) of sym(fb) / volume, fb row-major."""
    s = [[0.5 * (fb[3 * a + b] + fb[3 * b + a]) / volume for b in range(3)] for a in range(3)]
    p = (s[0][0] + s[1][1] + s[2][2]) / 3.0
    dev2 = sum((s[a][b] - (p if a == b else 0.0)) ** 2 for a in range(3) for b in range(3))
    return p, math.sqrt(1.5 * dev2)


grains = XMLPolyDataReader(FileName=[grains_file])
contacts = XMLPolyDataReader(FileName=[contacts_file])
# As in the GUI, where a filter is created on data already read: the region then starts on the
# input's bounds (as Clip's does).
grains.UpdatePipeline()
contacts.UpdatePipeline()

stress = QuicksandStress(Input=contacts)  # noqa: F821 (defined by LoadPlugin)
# Array properties default to the run directory's names, and the box starts on the input.
for prop, name in (("ContactPointArray", "contact_point"), ("BranchArray", "branch"),
                   ("NormalForceArray", "normal_force"),
                   ("TangentialForceArray", "tangential_force"), ("WallArray", "wall")):
    if stress.GetPropertyValue(prop) != name:
        failures.append(f"{prop} defaults to {stress.GetPropertyValue(prop)!r}, not {name!r}")
stress.Region = "Box"
bounds = contacts.GetDataInformation().GetBounds()
expect("box starts at the input's corner", stress.Region.Position[0], bounds[0])
expect("box starts with the input's length", stress.Region.Length[1], bounds[3] - bounds[2])

# The box [0, 1.4] x [0, 1.2] x [0, 1.2]: grain-grain contacts c0 and c1 (tiny_assembly.h).
stress.Region.Position = [0.0, 0.0, 0.0]
stress.Region.Length = [1.4, 1.2, 1.2]
box_volume = 1.4 * 1.2 * 1.2
p, q = invariants([1.8, 0.0, 0.0, 0.45, 2.7, 0.0, 0.0, -0.9, 0.0], box_volume)
expect("region_volume", field(stress, "region_volume"), box_volume)
expect("p_eff", field(stress, "p_eff"), p)
expect("q_eff", field(stress, "q_eff"), q)
expect("contacts_in_region", field(stress, "contacts_in_region"), 2)

coordination = QuicksandCoordination(Input=grains, Contacts=contacts)  # noqa: F821
coordination.Region = "Box"
coordination.Region.Position = [0.0, 0.0, 0.0]
coordination.Region.Length = [1.4, 1.2, 1.2]
expect("cn", field(coordination, "cn"), 1.5)
expect("cn_mech", field(coordination, "cn_mech"), 1.0)
coordination.WholeSample = 1
expect("whole-sample cn", field(coordination, "cn"), 0.8)

window_map = QuicksandWindowMap(Input=grains, Contacts=contacts)  # noqa: F821
window_map.WindowCount = [3, 1, 1]
window_map.Overlap = 0.25
window_map.Bounds = [0.0, 2.0, 0.0, 2.5, 0.0, 2.0]
image = servermanager.Fetch(window_map)
expect("window 0 cn", image.GetCellData().GetArray("cn").GetValue(0), 1.5)
expect("window 0 p_eff", image.GetCellData().GetArray("p_eff").GetValue(0), 2.7 / 12.0)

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
print("plugin test passed")
