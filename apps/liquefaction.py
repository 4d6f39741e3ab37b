"""The liquefaction rule that `quicksand plot` and `quicksand study` share (embedded beside them):
a run has liquefied at the first axial strain where p' is below LIQUEFIED of its peak so far, so a
sample that only hardens never has, whatever its start (the acceptance tests' threshold, 10%)."""

LIQUEFIED = 0.1


def liquefaction_strain(eps_z, p_eff):
    """The first eps_z of the series where p' < LIQUEFIED x its peak so far; None if never."""
    peak = -float("inf")
    for e, p in zip(eps_z, p_eff):
        peak = max(peak, p)
        if p < LIQUEFIED * peak:
            return e
    return None
