"""A GPS-like satellite constellation and the geometry of a fix (book Sec 4.7).

24 satellites (the book's minimum constellation, L3653) on circular orbits of radius
26 560 km (period half a sidereal day), 6 planes inclined 55 deg with ascending nodes 60 deg
apart, 4 satellites per plane 90 deg apart, planes staggered 15 deg.  Positions are Earth-fixed
(ECEF, WGS84) at time t; a receiver at a geodetic point sees them in its local ENU frame, which is
the world frame (x east, y north, z up).  DOPs come from the pseudorange geometry matrix
G = [-e^T 1] of the visible lines of sight e: Q = (G^T G)^-1, HDOP = sqrt(Q_EE + Q_NN).
"""
from __future__ import annotations

import math

import numpy as np

MU_EARTH = 3.986004418e14          # m^3/s^2
OMEGA_EARTH = 7.2921151467e-5      # rad/s
WGS84_A = 6378137.0
WGS84_F = 1.0 / 298.257223563
WGS84_E2 = WGS84_F * (2.0 - WGS84_F)
SIDEREAL_DAY_S = 86164.0905
#: circular orbit of period half a sidereal day (Kepler's third law): ~26 561.7 km
ORBIT_RADIUS_M = (MU_EARTH * (SIDEREAL_DAY_S / 2.0 / (2.0 * math.pi)) ** 2) ** (1.0 / 3.0)
INCLINATION_RAD = math.radians(55.0)


def geodetic_to_ecef(lat_deg: float, lon_deg: float, alt_m: float) -> np.ndarray:
    lat, lon = math.radians(lat_deg), math.radians(lon_deg)
    n = WGS84_A / math.sqrt(1.0 - WGS84_E2 * math.sin(lat) ** 2)
    return np.array([(n + alt_m) * math.cos(lat) * math.cos(lon), (n + alt_m) * math.cos(lat) * math.sin(lon),
                     (n * (1.0 - WGS84_E2) + alt_m) * math.sin(lat)])


def ecef_to_enu_matrix(lat_deg: float, lon_deg: float) -> np.ndarray:
    """Rows: east, north, up unit vectors in ECEF."""
    lat, lon = math.radians(lat_deg), math.radians(lon_deg)
    sl, cl, so, co = math.sin(lat), math.cos(lat), math.sin(lon), math.cos(lon)
    return np.array([[-so, co, 0.0], [-sl * co, -sl * so, cl], [cl * co, cl * so, sl]])


def local_to_geodetic(x_east: float, y_north: float, lat0_deg: float, lon0_deg: float) -> tuple[float, float]:
    """Tangent-plane ENU offset -> latitude, longitude (deg) with the WGS84 meridian and prime-
    vertical radii at the origin (error ~ d^2/R: below 2 mm within 100 m)."""
    lat0 = math.radians(lat0_deg)
    w = 1.0 - WGS84_E2 * math.sin(lat0) ** 2
    r_meridian = WGS84_A * (1.0 - WGS84_E2) / w ** 1.5
    r_prime = WGS84_A / math.sqrt(w)
    return (lat0_deg + math.degrees(y_north / r_meridian),
            lon0_deg + math.degrees(x_east / (r_prime * math.cos(lat0))))


def orbit_period_s() -> float:
    return 2.0 * math.pi * math.sqrt(ORBIT_RADIUS_M ** 3 / MU_EARTH)


def satellite_ecef(t: float) -> np.ndarray:
    """(24, 3) Earth-fixed positions at time t (s) of the constellation."""
    n = 2.0 * math.pi / orbit_period_s()
    out = np.empty((24, 3))
    for p in range(6):
        raan = math.radians(60.0 * p)
        for k in range(4):
            u = math.radians(90.0 * k + 15.0 * p) + n * t
            orb = ORBIT_RADIUS_M * np.array([math.cos(u), math.sin(u) * math.cos(INCLINATION_RAD),
                                             math.sin(u) * math.sin(INCLINATION_RAD)])
            c, s = math.cos(raan), math.sin(raan)
            inertial = np.array([c * orb[0] - s * orb[1], s * orb[0] + c * orb[1], orb[2]])
            g = OMEGA_EARTH * t                       # Earth rotation since the epoch
            out[4 * p + k] = [math.cos(g) * inertial[0] + math.sin(g) * inertial[1],
                              -math.sin(g) * inertial[0] + math.cos(g) * inertial[1], inertial[2]]
    return out


def sky(t: float, lat_deg: float, lon_deg: float, alt_m: float = 0.0) -> np.ndarray:
    """(24, 3) unit line-of-sight vectors (ENU) from the receiver to every satellite."""
    rx = geodetic_to_ecef(lat_deg, lon_deg, alt_m)
    los = (satellite_ecef(t) - rx) @ ecef_to_enu_matrix(lat_deg, lon_deg).T
    return los / np.linalg.norm(los, axis=1, keepdims=True)


def elevation(los: np.ndarray) -> np.ndarray:
    return np.arcsin(np.clip(los[..., 2], -1.0, 1.0))


def dop(los: np.ndarray) -> dict:
    """DOPs of the lines of sight (N >= 4, ENU unit vectors): Q = (G^T G)^-1 with G = [-e 1]."""
    g = np.column_stack([-los, np.ones(len(los))])
    q = np.linalg.inv(g.T @ g)
    return {"Q": q, "hdop": math.sqrt(q[0, 0] + q[1, 1]), "vdop": math.sqrt(q[2, 2]),
            "pdop": math.sqrt(q[0, 0] + q[1, 1] + q[2, 2])}


__all__ = ["geodetic_to_ecef", "ecef_to_enu_matrix", "local_to_geodetic", "orbit_period_s", "satellite_ecef",
           "sky", "elevation", "dop"]
