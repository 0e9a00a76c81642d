import numpy as np
import pytest

from workers.mission.constellation import study_layout, walker

RAD = np.pi / 180


def _study(count, planes):
    return study_layout(
        count,
        360 / count * RAD,
        [p * RAD for p in planes],
        "MOON_J2000_EQ",
        1837.4,
        0.0,
        90 * RAD,
        0.0,
    )


def test_numbering_against_brief_examples():
    triple = _study(30, [0, 120, 240])
    assert np.degrees(triple.ta_rad[3]) == pytest.approx(36.0)
    assert np.degrees(triple.raan_rad[3]) == pytest.approx(0.0)
    quad = _study(40, [0, 90, 225, 315])
    assert np.degrees(quad.ta_rad[3]) == pytest.approx(27.0)
    assert np.degrees(quad.raan_rad[3]) == pytest.approx(315.0)


def test_walker_delta_phasing():
    w = walker(6, 3, 1, "MOON_J2000_EQ", 1837.4, 0.0, 1.0, 0.0)
    assert np.degrees(w.raan_rad).round(6).tolist() == [0, 0, 120, 120, 240, 240]
    assert np.degrees(w.ta_rad).round(6).tolist() == [0, 180, 60, 240, 120, 300]
