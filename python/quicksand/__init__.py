"""Quicksand's engine from Python (docs/python.md).

    import quicksand
    scene = quicksand.Scene("scenes/quick/loose.toml")
    result = quicksand.run(scene, "runs/loose", callback=lambda sim, stage: ..., every=1000)

Scenes (files, TOML text or dicts of the same tables), simulations whose grains are NumPy arrays,
the measures of series.csv and run.json, checkpoints, and whole runs with a callback, all on the
same engine code as the `quicksand` command.
"""
from ._quicksand import (  # noqa: F401
    CheckpointError,
    RunDirectoryError,
    Scene,
    SceneError,
    Simulation,
    Wall,
    final_measures,
    invariants,
    measure,
    run,
    set_threads,
    stress,
    threads,
)

__all__ = [
    "CheckpointError", "RunDirectoryError", "Scene", "SceneError", "Simulation", "Wall",
    "final_measures", "invariants", "measure", "run", "set_threads", "stress", "threads",
]
