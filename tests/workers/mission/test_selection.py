import numpy as np

from workers.mission.selection import count_handovers, select


def _study_ssm(range_km: np.ndarray, visible: np.ndarray) -> np.ndarray:
    """The study's algorithm, written the slow way: at each sample the in-view satellite of
    least range, 0 when none."""
    out = []
    for n in range(range_km.shape[1]):
        candidates = [(range_km[k, n], k + 1) for k in range(range_km.shape[0]) if visible[k, n]]
        out.append(min(candidates)[1] if candidates else 0)
    return np.array(out)


def test_min_range_equals_the_study_algorithm():
    rng = np.random.default_rng(5)
    range_km = rng.uniform(100, 900, (7, 300))
    visible = rng.random((7, 300)) < 0.3
    assert np.array_equal(select(-range_km, visible, 60.0), _study_ssm(range_km, visible))


def test_hysteresis_never_hands_over_inside_min_dwell_while_linked():
    rng = np.random.default_rng(9)
    range_km = rng.uniform(100, 900, (5, 2000))
    visible = rng.random((5, 2000)) < 0.6
    step, dwell = 60.0, 600.0
    chosen = select(-range_km, visible, step, dwell)
    start = 0
    for n in range(1, chosen.size):
        if chosen[n] != chosen[n - 1]:
            if chosen[n - 1] > 0 and visible[chosen[n - 1] - 1, n]:
                assert (n - start) * step >= dwell  # handover only after the dwell
            start = n
    assert count_handovers(chosen) < count_handovers(select(-range_km, visible, step))
