"""pvbatch: the plugin's Quicksand Stress of the central box on the run's written snapshots, at
each step of the in-situ stress.csv, must equal the in-situ values to the bit.

usage: pvbatch snapshot_stress.py PLUGIN RUN.pvd STRESS.csv   (exit 2: a value differs)
"""
import csv
import os
import sys

from paraview import servermanager
from paraview.simple import ExtractBlock, LoadPlugin, PVDReader

plugin, pvd, stress_csv = sys.argv[1:4]
LoadPlugin(plugin, remote=False, ns=globals())
run = PVDReader(FileName=pvd)
contacts = ExtractBlock(Input=run, Selectors=["/Root/contacts"])
stress = QuicksandStress(Input=contacts)  # noqa: F821
stress.Region = "Box"
differences = []
with open(stress_csv) as f:
    rows = list(csv.DictReader(f))
for row in rows:
    t = float(row["time"])
    if t not in run.TimestepValues:
        differences.append(f"step {row['step']}: no snapshot at t = {t!r} (snapshots at {list(run.TimestepValues)})")
        continue
    contacts.UpdatePipeline(t)
    size = servermanager.Fetch(contacts).GetBlock(0).GetFieldData().GetArray("box_size")
    stress.Region.Position = [0.25 * size.GetComponent(0, a) for a in range(3)]
    stress.Region.Length = [0.5 * size.GetComponent(0, a) for a in range(3)]
    stress.UpdatePipeline(t)
    data = servermanager.Fetch(stress)
    it = data.NewIterator()
    it.InitTraversal()
    fields = it.GetCurrentDataObject().GetFieldData()
    tensor = fields.GetArray("effective_stress")
    got = {"p_eff": fields.GetArray("p_eff").GetComponent(0, 0), "q_eff": fields.GetArray("q_eff").GetComponent(0, 0),
           "contacts_in_region": fields.GetArray("contacts_in_region").GetComponent(0, 0)}
    got.update({f"sigma_{i}{j}": tensor.GetComponent(0, 3 * a + b) for a, i in enumerate("xyz") for b, j in enumerate("xyz")})
    for name, value in got.items():
        if value != float(row[name]):
            differences.append(f"step {row['step']} {name}: {value!r} on the snapshot, {row[name]} in situ")
if differences or not rows:
    print("\n".join(differences) or "no rows", flush=True)
    os._exit(2)
print(f"snapshot stress: equal at {len(rows)} steps ({len(rows) * 12} values)", flush=True)
os._exit(0)
