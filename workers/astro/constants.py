"""Physical constants, each with its unit in its name and its source beside it."""

from __future__ import annotations

# DE440 (Park et al. 2021, AJ 161 105, Table 8): GM values in km^3/s^2.
GM_EARTH_DE440_KM3_S2 = 398600.435507
GM_SUN_DE440_KM3_S2 = 132712440041.279419
GM_MOON_DE440_KM3_S2 = 4902.800118

# IAU 2015 nominal radii (Resolution B3) and the Moon's mean radius (IAU WGCCRE 2009).
R_SUN_KM = 695700.0
R_EARTH_EQ_KM = 6378.1366
R_MOON_MEAN_KM = 1737.4

AU_KM = 149597870.700  # IAU 2012 Resolution B2
SPEED_OF_LIGHT_KM_S = 299792.458
SPEED_OF_LIGHT_M_S = 299792458.0

# Total solar irradiance at 1 au (Kopp & Lean 2011, GRL 38 L01706): 1360.8 W/m^2.
SOLAR_IRRADIANCE_1AU_W_M2 = 1360.8
SOLAR_PRESSURE_1AU_N_M2 = SOLAR_IRRADIANCE_1AU_W_M2 / SPEED_OF_LIGHT_M_S

DAY_S = 86400.0
J2000_JD = 2451545.0  # 2000-01-01T12:00:00 TT (and TDB), Julian date
ARCSEC_RAD = 4.84813681109536e-06  # pi / (180 * 3600)
