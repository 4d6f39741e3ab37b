"""ParaView reads a distributed run's snapshots, whose grains, contacts and pores are written in
one piece a rank (a multipiece block of the .vtm), as the one-process run's: at every time of
run.pvd the grains' points and arrays, the contacts' and walls' arrays and every pore cell's
corners and arrays, the pieces taken in order, equal those of the one-process snapshot, value for
value.

usage: pvbatch pieces_in_paraview.py ONE/run.pvd RANKS/run.pvd

Prints "pieces test passed"; exit status 2 when a value differs or the script fails (the retrying
wrapper, run_pvbatch.sh, does not retry that).
"""
import os
import sys
import traceback

import numpy
from paraview import servermanager
from paraview.simple import OpenDataFile, PVDReader
from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkCommonDataModel import vtkCompositeDataSet


def fail_without_retry(kind, value, trace):
    traceback.print_exception(kind, value, trace)
    sys.stderr.flush()
    os._exit(2)


sys.excepthook = fail_without_retry
failures = []


def blocks(reader, time):
    reader.UpdatePipeline(time)
    data = servermanager.Fetch(reader)
    return {data.GetMetaData(i).Get(vtkCompositeDataSet.NAME()): data.GetBlock(i)
            for i in range(data.GetNumberOfBlocks())}


def pieces(block):
    """A block's datasets: a multipiece's pieces in order, or the one dataset."""
    if block.IsA('vtkMultiPieceDataSet'):
        return [block.GetPiece(k) for k in range(block.GetNumberOfPieces())]
    return [block]


def joined(block, of):
    """`of(dataset)` (a numpy array) of every piece, in order, as one array."""
    return numpy.concatenate([of(d) for d in pieces(block)])


def table(block, group):
    """The arrays of `group` ('point', 'cell' or 'field') of a block's pieces joined: name -> array."""
    attributes = {'point': lambda d: d.GetPointData(), 'cell': lambda d: d.GetCellData(),
                  'field': lambda d: d.GetFieldData()}[group]
    first = attributes(pieces(block)[0])
    names = [first.GetArrayName(k) for k in range(first.GetNumberOfArrays())]
    if group == 'field':
        return {name: vtk_to_numpy(first.GetArray(name)) for name in names}
    return {name: joined(block, lambda d: vtk_to_numpy(attributes(d).GetArray(name))) for name in names}


def same_arrays(what, a, b, group, by_pair=False):
    """Block a's arrays of `group` against block b's pieces joined; `by_pair`: each side's rows
    taken in the order of their (id_i, id_j, wall), as a piece lists its own grains' contacts."""
    want, got = table(a, group), table(b, group)
    if sorted(want) != sorted(got):
        failures.append(f'{what}: {group} arrays {sorted(got)}, one process {sorted(want)}')
        return
    if by_pair:
        for t in (want, got):
            order = numpy.lexsort((t['wall'], t['id_j'], t['id_i']))
            for name in t:
                t[name] = t[name][order]
    for name in want:
        if not numpy.array_equal(want[name], got[name]):
            failures.append(f'{what}: {group} array {name} differs')


def corners(grid):
    points = vtk_to_numpy(grid.GetPoints().GetData())
    ids = vtk_to_numpy(grid.GetCells().GetConnectivityArray()).reshape(-1, 4)
    return points[ids]


one, ranks = PVDReader(FileName=sys.argv[1]), PVDReader(FileName=sys.argv[2])
times = list(one.TimestepValues)
if len(times) < 3 or list(ranks.TimestepValues) != times:
    failures.append(f'times {list(ranks.TimestepValues)}, one process {times} (3 or more expected)')
for t in times:
    a, b = blocks(one, t), blocks(ranks, t)
    if sorted(a) != sorted(b) or 'pores' not in a:
        failures.append(f't = {t}: blocks {sorted(b)}, one process {sorted(a)}')
        continue
    if not all(b[name].IsA('vtkMultiPieceDataSet') and b[name].GetNumberOfPieces() == 3
               for name in ('grains', 'contacts', 'pores')):
        failures.append(f't = {t}: expected the grains, contacts and pores in 3 pieces')
        continue
    points = lambda d: vtk_to_numpy(d.GetPoints().GetData())
    if not numpy.array_equal(points(a['grains']), joined(b['grains'], points)):
        failures.append(f't = {t}: the grains\' points differ')
    same_arrays(f't = {t}, grains', a['grains'], b['grains'], 'point')
    same_arrays(f't = {t}, grains', a['grains'], b['grains'], 'field')
    same_arrays(f't = {t}, contacts', a['contacts'], b['contacts'], 'cell', by_pair=True)
    for name in ('walls', 'pores'):
        same_arrays(f't = {t}, {name}', a[name], b[name], 'cell')
    if not numpy.array_equal(corners(a['pores']), joined(b['pores'], corners)):
        failures.append(f't = {t}: the pore cells\' corners differ')

# The summaries beside the pieces (grains.pvtp, contacts.pvtp, pores.pvtu): one dataset each, the
# pieces appended, as the plugin's filters take them.
last = os.path.join(os.path.dirname(sys.argv[2]), 'snapshots', 'step_%010d' % int(blocks(one, times[-1])['grains']
                                                                                  .GetFieldData().GetArray('step').GetValue(0)))
a = blocks(one, times[-1])
for name, summary in (('grains', 'grains.pvtp'), ('contacts', 'contacts.pvtp'), ('pores', 'pores.pvtu')):
    data = servermanager.Fetch(OpenDataFile(os.path.join(last, summary)))
    if data.IsA('vtkCompositeDataSet'):
        failures.append(f'{summary}: read as a composite, expected one dataset')
        continue
    if data.GetNumberOfCells() != a[name].GetNumberOfCells():
        failures.append(f'{summary}: {data.GetNumberOfCells()} cells, the one-process {name} {a[name].GetNumberOfCells()}')
    if name == 'grains' and not numpy.array_equal(vtk_to_numpy(data.GetPoints().GetData()),
                                                  vtk_to_numpy(a['grains'].GetPoints().GetData())):
        failures.append(f'{summary}: the points differ from the one-process grains')

for f in failures:
    print('FAIL: ' + f)
if failures:
    sys.stdout.flush()
    os._exit(2)
print(f'pieces test passed ({len(times)} snapshots)')
